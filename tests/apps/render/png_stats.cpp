// m2r_png_stats FILE.png [--near #rrggbb TOL]...: facts about a screenshot for the render test, one
// "key value" per line: width, height, unique colours, the fraction of pixels that differ from the
// background (the top-left pixel), the box of those pixels, whether a 3-px border is pure background, and
// for each --near colour the number of pixels within TOL (max channel difference, 0..255) of it.
#include <png.h>

#include <algorithm>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <set>
#include <string>
#include <vector>

int main(int argc, char** argv) {
  if (argc < 2) {
    std::fprintf(stderr, "usage: %s FILE.png [--near #rrggbb TOL]...\n", argv[0]);
    return 2;
  }
  png_image image;
  std::memset(&image, 0, sizeof image);
  image.version = PNG_IMAGE_VERSION;
  if (!png_image_begin_read_from_file(&image, argv[1])) {
    std::fprintf(stderr, "png_stats: cannot read %s: %s\n", argv[1], image.message);
    return 2;
  }
  image.format = PNG_FORMAT_RGB;
  std::vector<unsigned char> px(PNG_IMAGE_SIZE(image));
  if (!png_image_finish_read(&image, nullptr, px.data(), 0, nullptr)) {
    std::fprintf(stderr, "png_stats: cannot decode %s: %s\n", argv[1], image.message);
    return 2;
  }
  const int w = static_cast<int>(image.width), h = static_cast<int>(image.height);
  auto at = [&](int x, int y) { return &px[(static_cast<size_t>(y) * w + x) * 3]; };
  const unsigned char* bg = at(0, 0);
  const unsigned char bgc[3] = {bg[0], bg[1], bg[2]};
  std::set<unsigned> colours;
  long differ = 0;
  int x0 = w, y0 = h, x1 = -1, y1 = -1;
  bool border_clean = true;
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x) {
      const unsigned char* p = at(x, y);
      colours.insert((unsigned(p[0]) << 16) | (unsigned(p[1]) << 8) | p[2]);
      const bool is_bg = p[0] == bgc[0] && p[1] == bgc[1] && p[2] == bgc[2];
      if (is_bg) continue;
      ++differ;
      x0 = std::min(x0, x), y0 = std::min(y0, y), x1 = std::max(x1, x), y1 = std::max(y1, y);
      if (x < 3 || y < 3 || x >= w - 3 || y >= h - 3) border_clean = false;
    }
  std::printf("width %d\nheight %d\nunique_colours %zu\nbackground #%02x%02x%02x\n", w, h, colours.size(), bgc[0], bgc[1], bgc[2]);
  std::printf("content_fraction %.6f\ncontent_box %d %d %d %d\nborder_clean %d\n",
              static_cast<double>(differ) / (static_cast<double>(w) * h), x0, y0, x1, y1, border_clean ? 1 : 0);
  if ((argc - 2) % 3 != 0) {
    std::fprintf(stderr, "png_stats: expected --near #rrggbb TOL triples after the file\n");
    return 2;
  }
  for (int a = 2; a + 2 < argc; a += 3) {
    if (std::strcmp(argv[a], "--near") != 0 || std::strlen(argv[a + 1]) != 7 || argv[a + 1][0] != '#') {
      std::fprintf(stderr, "png_stats: expected --near #rrggbb TOL, got '%s %s'\n", argv[a], argv[a + 1]);
      return 2;
    }
    const long c = std::strtol(argv[a + 1] + 1, nullptr, 16);
    const int r = (c >> 16) & 255, g = (c >> 8) & 255, b = c & 255;
    const int tol = std::atoi(argv[a + 2]);
    long n = 0;
    for (int y = 0; y < h; ++y)
      for (int x = 0; x < w; ++x) {
        const unsigned char* p = at(x, y);
        if (std::abs(p[0] - r) <= tol && std::abs(p[1] - g) <= tol && std::abs(p[2] - b) <= tol) ++n;
      }
    std::printf("near %s %ld\n", argv[a + 1], n);
  }
  return 0;
}
