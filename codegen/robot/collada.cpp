// Minimal COLLADA 1.4 reader: the vertex positions of every instanced triangle
// mesh, with node transforms (<matrix>, <translate>, <rotate>, <scale>, applied
// in document order) and the asset's <unit meter>. The up_axis is not applied:
// URDF consumers (Gazebo, RViz through urdfdom) use the raw coordinates, and the
// URDF <collision><origin> already accounts for the Y-up authoring.
#include <tinyxml.h>

#include <cmath>
#include <map>
#include <sstream>

#include "common/output.hpp"
#include "robot/robot_gen.hpp"

namespace prescient::codegen {
namespace {

std::vector<double> parseNumbers(const std::string& file, const char* what, const char* text) {
  std::vector<double> v;
  if (text == nullptr) return v;
  std::istringstream ss(text);
  std::string tok;
  while (ss >> tok) {
    char* end = nullptr;
    const double x = std::strtod(tok.c_str(), &end);
    if (end == tok.c_str() || *end != '\0' || !std::isfinite(x))
      throw CodegenError(file + ": <" + what + ">: not a finite number: '" + tok + "'");
    v.push_back(x);
  }
  return v;
}

std::string idOf(const std::string& url) { return !url.empty() && url[0] == '#' ? url.substr(1) : url; }

const TiXmlElement* child(const TiXmlElement* e, const char* name) { return e ? e->FirstChildElement(name) : nullptr; }

struct Reader {
  std::string file;
  std::map<std::string, const TiXmlElement*> ids;
  std::vector<Eigen::Vector3d> out;
  int instances = 0;

  void indexIds(const TiXmlElement* e) {
    for (; e; e = e->NextSiblingElement()) {
      if (const char* id = e->Attribute("id")) ids[id] = e;
      indexIds(e->FirstChildElement());
    }
  }

  const TiXmlElement* byId(const std::string& id, const char* what) const {
    auto it = ids.find(id);
    if (it == ids.end()) throw CodegenError(file + ": <" + what + ">: reference to missing id '" + id + "'");
    return it->second;
  }

  std::vector<Eigen::Vector3d> meshPositions(const TiXmlElement* geometry) const {
    const std::string gid = geometry->Attribute("id") ? geometry->Attribute("id") : "?";
    const TiXmlElement* mesh = child(geometry, "mesh");
    if (!mesh) throw CodegenError(file + ": <geometry id=\"" + gid + "\">: no <mesh> (only triangle meshes are supported)");
    const TiXmlElement* vertices = child(mesh, "vertices");
    if (!vertices) throw CodegenError(file + ": <geometry id=\"" + gid + "\">: <mesh> has no <vertices>");
    const TiXmlElement* source = nullptr;
    for (const TiXmlElement* in = vertices->FirstChildElement("input"); in; in = in->NextSiblingElement("input")) {
      if (in->Attribute("semantic") && std::string(in->Attribute("semantic")) == "POSITION")
        source = byId(idOf(in->Attribute("source") ? in->Attribute("source") : ""), "input");
    }
    if (!source) throw CodegenError(file + ": <geometry id=\"" + gid + "\">: <vertices> has no POSITION input");
    const TiXmlElement* fa = child(source, "float_array");
    if (!fa) throw CodegenError(file + ": <source>: no <float_array> of positions");
    std::vector<double> v = parseNumbers(file, "float_array", fa->GetText());
    int stride = 3;
    if (const TiXmlElement* acc = child(child(source, "technique_common"), "accessor")) {
      if (acc->Attribute("stride")) stride = std::atoi(acc->Attribute("stride"));
    }
    if (stride < 3) throw CodegenError(file + ": <accessor>: position stride " + std::to_string(stride) + " < 3");
    if (v.size() % static_cast<std::size_t>(stride) != 0)
      throw CodegenError(file + ": <float_array>: " + std::to_string(v.size()) + " values is not a multiple of the stride " +
                         std::to_string(stride));
    std::vector<Eigen::Vector3d> pts;
    for (std::size_t i = 0; i + 2 < v.size(); i += static_cast<std::size_t>(stride)) pts.emplace_back(v[i], v[i + 1], v[i + 2]);
    return pts;
  }

  void visitNode(const TiXmlElement* node, Eigen::Affine3d T) {
    for (const TiXmlElement* e = node->FirstChildElement(); e; e = e->NextSiblingElement()) {
      const std::string tag = e->Value();
      if (tag == "matrix") {
        auto m = parseNumbers(file, "matrix", e->GetText());
        if (m.size() != 16) throw CodegenError(file + ": <matrix>: expected 16 numbers");
        Eigen::Matrix4d M;
        for (int i = 0; i < 4; ++i)
          for (int j = 0; j < 4; ++j) M(i, j) = m[4 * i + j];
        T = T * Eigen::Affine3d(M);
      } else if (tag == "translate") {
        auto t = parseNumbers(file, "translate", e->GetText());
        if (t.size() != 3) throw CodegenError(file + ": <translate>: expected 3 numbers");
        T = T * Eigen::Translation3d(t[0], t[1], t[2]);
      } else if (tag == "rotate") {
        auto r = parseNumbers(file, "rotate", e->GetText());
        if (r.size() != 4) throw CodegenError(file + ": <rotate>: expected 4 numbers");
        Eigen::Vector3d axis(r[0], r[1], r[2]);
        if (axis.norm() > 0) T = T * Eigen::AngleAxisd(r[3] * M_PI / 180.0, axis.normalized());
      } else if (tag == "scale") {
        auto s = parseNumbers(file, "scale", e->GetText());
        if (s.size() != 3) throw CodegenError(file + ": <scale>: expected 3 numbers");
        T = T * Eigen::Scaling(s[0], s[1], s[2]);
      } else if (tag == "lookat" || tag == "skew") {
        throw CodegenError(file + ": <" + tag + ">: node transform not supported");
      }
    }
    for (const TiXmlElement* e = node->FirstChildElement(); e; e = e->NextSiblingElement()) {
      const std::string tag = e->Value();
      if (tag == "instance_geometry") {
        const TiXmlElement* g = byId(idOf(e->Attribute("url") ? e->Attribute("url") : ""), "instance_geometry");
        for (const auto& p : meshPositions(g)) out.push_back(T * p);
        ++instances;
      } else if (tag == "instance_node") {
        visitNode(byId(idOf(e->Attribute("url") ? e->Attribute("url") : ""), "instance_node"), T);
      } else if (tag == "node") {
        visitNode(e, T);
      }
    }
  }
};

}  // namespace

std::vector<Eigen::Vector3d> readColladaVertices(const std::string& path) {
  TiXmlDocument doc;
  if (!doc.LoadFile(path.c_str())) {
    if (doc.ErrorId() == TiXmlBase::TIXML_ERROR_OPENING_FILE) throw CodegenError(path + ": cannot open mesh file");
    throw CodegenError(path + ": line " + std::to_string(doc.ErrorRow()) + ": malformed XML: " + doc.ErrorDesc());
  }
  const TiXmlElement* root = doc.RootElement();
  if (!root || std::string(root->Value()) != "COLLADA") throw CodegenError(path + ": root element is not <COLLADA>");
  Reader r;
  r.file = path;
  r.indexIds(root->FirstChildElement());
  double meter = 1.0;
  if (const TiXmlElement* unit = child(child(root, "asset"), "unit")) {
    if (unit->Attribute("meter")) meter = std::atof(unit->Attribute("meter"));
    if (!(meter > 0)) throw CodegenError(path + ": <unit>: meter must be positive");
  }
  const TiXmlElement* scene = nullptr;
  if (const TiXmlElement* inst = child(child(root, "scene"), "instance_visual_scene")) {
    scene = r.byId(idOf(inst->Attribute("url") ? inst->Attribute("url") : ""), "instance_visual_scene");
  } else {
    scene = child(child(root, "library_visual_scenes"), "visual_scene");
  }
  if (scene) r.visitNode(scene, Eigen::Affine3d::Identity());
  if (r.instances == 0) {
    // No scene instancing geometry: take every geometry as is.
    for (const TiXmlElement* g = child(child(root, "library_geometries"), "geometry"); g; g = g->NextSiblingElement("geometry"))
      for (const auto& p : r.meshPositions(g)) r.out.push_back(p);
  }
  if (r.out.empty()) throw CodegenError(path + ": <library_geometries>: the mesh has no vertices");
  for (auto& p : r.out) p *= meter;
  return r.out;
}

}  // namespace prescient::codegen
