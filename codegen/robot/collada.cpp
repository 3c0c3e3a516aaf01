// Minimal COLLADA 1.4 reader: the vertex positions of every instanced triangle
// mesh, with node transforms (<matrix>, <translate>, <rotate>, <scale>, applied
// in document order) and the asset's <unit meter>. The up_axis is not applied:
// URDF consumers (Gazebo, RViz through urdfdom) use the raw coordinates, and the
// URDF <collision><origin> already accounts for the Y-up authoring.
//
// Bounds (F7: malformed files must give an error, not a stack overflow or an
// endless expansion): XML nesting <= kMaxXmlDepth (256) levels, checked on the
// text before TinyXML parses it; the scene graph is walked with at most
// kMaxNodeDepth (256) nested <node>/<instance_node> levels; an <instance_node>
// that refers to a node on its own path (itself, an ancestor, or a mutual
// cycle) is an error; at most kMaxNodeVisits (100,000) node visits and
// kMaxVertices (5,000,000) output vertices (exponential <instance_node>
// sharing otherwise multiplies the work).
#include <tinyxml.h>

#include <cmath>
#include <fstream>
#include <map>
#include <set>
#include <sstream>

#include "common/output.hpp"
#include "common/xml_guard.hpp"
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

constexpr int kMaxNodeDepth = 256;
constexpr long kMaxNodeVisits = 100000;
constexpr std::size_t kMaxVertices = 5000000;

std::string idOf(const std::string& url) { return !url.empty() && url[0] == '#' ? url.substr(1) : url; }

const TiXmlElement* child(const TiXmlElement* e, const char* name) { return e ? e->FirstChildElement(name) : nullptr; }

struct Reader {
  std::string file;
  std::map<std::string, const TiXmlElement*> ids;
  std::vector<Eigen::Vector3d> out;
  int instances = 0;
  long visits = 0;
  std::set<const TiXmlElement*> path;  // nodes being visited (the current path from the scene)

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

  static std::string nodeName(const TiXmlElement* node) {
    const char* id = node->Attribute("id");
    const char* name = node->Attribute("name");
    return "<" + std::string(node->Value()) + (id ? " id=" + cppStringLiteral(id) : name ? " name=" + cppStringLiteral(name) : std::string()) +
           "> (line " + std::to_string(node->Row()) + ")";
  }

  void visitNode(const TiXmlElement* node, Eigen::Affine3d T, int depth) {
    if (depth > kMaxNodeDepth)
      throw CodegenError(file + ": " + nodeName(node) + ": nodes nested deeper than " + std::to_string(kMaxNodeDepth) + " levels");
    if (++visits > kMaxNodeVisits)
      throw CodegenError(file + ": " + nodeName(node) + ": more than " + std::to_string(kMaxNodeVisits) +
                         " node visits (<instance_node> expanding the scene too much)");
    if (!path.insert(node).second)
      throw CodegenError(file + ": " + nodeName(node) + ": <instance_node> cycle: the node instances itself or one of its ancestors");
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
        const std::vector<Eigen::Vector3d> pts = meshPositions(g);
        if (pts.size() > kMaxVertices - out.size())
          throw CodegenError(file + ": " + nodeName(e) + ": more than " + std::to_string(kMaxVertices) + " vertices in the scene");
        for (const auto& p : pts) out.push_back(T * p);
        ++instances;
      } else if (tag == "instance_node") {
        const std::string url = e->Attribute("url") ? e->Attribute("url") : "";
        const TiXmlElement* target = byId(idOf(url), "instance_node");
        if (path.count(target))
          throw CodegenError(file + ": " + nodeName(node) + ": <instance_node url=" + cppStringLiteral(url) +
                             "> (line " + std::to_string(e->Row()) + "): cycle: it instances " + nodeName(target) +
                             ", which is the node itself or one of its ancestors");
        visitNode(target, T, depth + 1);
      } else if (tag == "node") {
        visitNode(e, T, depth + 1);
      }
    }
    path.erase(node);
  }
};

}  // namespace

std::vector<Eigen::Vector3d> readColladaVertices(const std::string& path) {
  {
    std::ifstream in(path, std::ios::binary);
    if (!in) throw CodegenError(path + ": cannot open mesh file");
    std::ostringstream text;
    text << in.rdbuf();
    checkXmlNesting(path, text.str());  // before TinyXML recurses into it
  }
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
  if (scene) r.visitNode(scene, Eigen::Affine3d::Identity(), 0);
  if (r.instances == 0) {
    // No scene instancing geometry: take every geometry as is.
    for (const TiXmlElement* g = child(child(root, "library_geometries"), "geometry"); g; g = g->NextSiblingElement("geometry")) {
      const std::vector<Eigen::Vector3d> pts = r.meshPositions(g);
      if (pts.size() > kMaxVertices - r.out.size())
        throw CodegenError(path + ": <library_geometries>: more than " + std::to_string(kMaxVertices) + " vertices");
      for (const auto& p : pts) r.out.push_back(p);
    }
  }
  if (r.out.empty()) throw CodegenError(path + ": <library_geometries>: the mesh has no vertices");
  for (auto& p : r.out) p *= meter;
  return r.out;
}

}  // namespace prescient::codegen
