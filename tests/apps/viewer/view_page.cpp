// m2r_view_page DATA.json OUT.html [TITLE]: writes the viewer page (m2r::report::viewerPageHtml) of a data
// file in the schema of docs/viewer.md, for the browser tests (tests/apps/viewer/viewer_test.sh) to open.
// The data is passed through as text, unchecked: the page itself must refuse bad data.
#include <cstdio>
#include <fstream>
#include <sstream>
#include <string>

#include "m2r/report/viewer_page.hpp"

int main(int argc, char** argv) {
  if (argc < 3 || argc > 4) {
    std::fprintf(stderr, "usage: %s DATA.json OUT.html [TITLE]\n", argv[0]);
    return 2;
  }
  std::ifstream in(argv[1], std::ios::binary);
  if (!in) {
    std::fprintf(stderr, "m2r_view_page: cannot read %s\n", argv[1]);
    return 2;
  }
  std::ostringstream data;
  data << in.rdbuf();
  const std::string page = m2r::report::viewerPageHtml(argc == 4 ? argv[3] : "m2r viewer test", data.str());
  const std::string tmp = std::string(argv[2]) + ".tmp";
  std::ofstream out(tmp, std::ios::binary);
  out << page;
  out.close();
  if (!out || std::rename(tmp.c_str(), argv[2]) != 0) {
    std::fprintf(stderr, "m2r_view_page: cannot write %s\n", argv[2]);
    return 1;
  }
  return 0;
}
