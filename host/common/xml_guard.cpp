#include "common/xml_guard.hpp"

#include <algorithm>

#include "common/output.hpp"

namespace prescient::codegen {

void checkXmlNesting(const std::string& path, const std::string& text, int maxDepth) {
  const std::size_t n = text.size();
  int depth = 0, line = 1;
  std::size_t i = 0;
  // Moves i past the first `end` at or after `from` (counting lines); false when there is none.
  auto skipPast = [&](std::size_t from, const char* end) {
    const std::size_t e = text.find(end, from);
    const std::size_t stop = e == std::string::npos ? n : e + std::char_traits<char>::length(end);
    line += static_cast<int>(std::count(text.begin() + static_cast<std::ptrdiff_t>(i), text.begin() + static_cast<std::ptrdiff_t>(stop), '\n'));
    i = stop;
    return e != std::string::npos;
  };
  while (i < n) {
    const char c = text[i];
    if (c == '\n') ++line;
    if (c != '<') {
      ++i;
      continue;
    }
    if (text.compare(i, 4, "<!--") == 0) {
      if (!skipPast(i + 4, "-->")) return;
    } else if (text.compare(i, 9, "<![CDATA[") == 0) {
      if (!skipPast(i + 9, "]]>")) return;
    } else if (text.compare(i, 2, "<?") == 0) {
      if (!skipPast(i + 2, "?>")) return;
    } else if (text.compare(i, 2, "<!") == 0 || text.compare(i, 2, "</") == 0) {
      const bool closing = text[i + 1] == '/';
      if (!skipPast(i + 2, ">")) return;
      if (closing) depth = std::max(0, depth - 1);
    } else {  // a start tag: to its '>' outside quoted attribute values
      std::size_t j = i + 1;
      char quote = 0;
      for (; j < n; ++j) {
        const char ch = text[j];
        if (ch == '\n') ++line;
        if (quote) {
          if (ch == quote) quote = 0;
        } else if (ch == '"' || ch == '\'') {
          quote = ch;
        } else if (ch == '>') {
          break;
        }
      }
      if (j >= n) return;
      if (text[j - 1] != '/' && ++depth > maxDepth)
        throw CodegenError(path + ":" + std::to_string(line) + ": elements nested deeper than " + std::to_string(maxDepth) +
                           " levels (a bound of the generator)");
      i = j + 1;
    }
  }
}

}  // namespace prescient::codegen
