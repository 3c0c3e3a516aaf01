#pragma once
// A guard run on XML text before TinyXML (or urdfdom's parser) sees it: both
// parse and destroy elements recursively, so a file of 20,000 nested elements
// overflows the stack inside the library. The scan is iterative.
#include <string>

namespace prescient::codegen {

/// Deepest element nesting accepted in a URDF or COLLADA file. Real files nest
/// < 20 levels (iCub's: COLLADA 6, URDF 5).
inline constexpr int kMaxXmlDepth = 256;

/// Throws CodegenError("<path>:<line>: elements nested deeper than <maxDepth>")
/// when `text` nests elements deeper than maxDepth. Comments, CDATA, processing
/// instructions, declarations and quoted attribute values are skipped; anything
/// malformed is left for the XML parser to report.
void checkXmlNesting(const std::string& path, const std::string& text, int maxDepth = kMaxXmlDepth);

}  // namespace prescient::codegen
