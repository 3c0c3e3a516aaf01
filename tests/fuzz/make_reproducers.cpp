// Writes the reproducers too large to commit (the fuzzers' inputs are at most
// 4 KB): 20,000 nested COLLADA <node>s (F7) and a 60,000-column QPS (F11).
//   make_reproducers <out dir>   ->  <out>/collada/..., <out>/qps/...
#include <filesystem>
#include <fstream>
#include <string>

int main(int argc, char** argv) {
  if (argc != 2) return 2;
  const std::filesystem::path out(argv[1]);
  std::filesystem::create_directories(out / "collada");
  std::filesystem::create_directories(out / "qps");
  {
    std::ofstream f(out / "collada" / "repro-F7-20000-nested-nodes.dae");
    f << "<?xml version=\"1.0\"?><COLLADA><library_geometries><geometry id=\"g\"><mesh><source id=\"p\">"
         "<float_array>0 0 0 1 0 0 0 1 0</float_array></source><vertices id=\"v\"><input semantic=\"POSITION\" "
         "source=\"#p\"/></vertices></mesh></geometry></library_geometries><library_visual_scenes><visual_scene id=\"s\">";
    for (int i = 0; i < 20000; ++i) f << "<node>";
    f << "<instance_geometry url=\"#g\"/>";
    for (int i = 0; i < 20000; ++i) f << "</node>";
    f << "</visual_scene></library_visual_scenes></COLLADA>\n";
    if (!f) return 1;
  }
  {
    std::ofstream f(out / "qps" / "repro-F11-60000-columns.qps");
    f << "NAME BIG\nROWS\n N obj\nCOLUMNS\n";
    for (int i = 1; i <= 60000; ++i) f << "    x" << i << " obj 1\n";
    f << "RHS\nBOUNDS\nENDATA\n";
    if (!f) return 1;
  }
  return 0;
}
