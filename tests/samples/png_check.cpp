// png_check: inspects the viewer's screenshots for the CTest suite.
//   png_check coverage IMAGE MIN MAX     foreground (not background) fraction within [MIN, MAX]
//                                        and the foreground is shaded, not flat
//   png_check differ A B REGION MIN MAX  fraction of REGION's pixels that differ between A and B
//                                        lies within [MIN, MAX]
//   png_check identical A B              byte-identical pixels
//   png_check foreground IMAGE REGION MIN MAX
//                                        foreground fraction of REGION (fractions of the whole
//                                        image here, not of the face box) within [MIN, MAX]
//   png_check pixels A B REGION MIN MAX  number of REGION's pixels (fractions of the whole image)
//                                        that differ between A and B within [MIN, MAX]
//   png_check tile SHEET FRAME COLUMN ROW  the contact sheet's tile (COLUMN, ROW), FRAME-sized,
//                                        holds FRAME's pixels (within 2 levels: box filter)
//   png_check inside WITH WITHOUT MIN_PIXELS MIN_FRACTION
//                                        what WITH adds to WITHOUT (the same view with an
//                                        overlay): at least MIN_PIXELS pixels, and at least
//                                        MIN_FRACTION of them inside WITHOUT's foreground (the
//                                        face's silhouette)
// The background is the colour of A's top-left pixel. REGION is "x0,y0,x1,y1" in fractions of
// the foreground bounding box of A (0,0 its top-left), so it follows the framing of the face.
#include <algorithm>
#include <cstdio>
#include <cstdlib>
#include <string>
#include <vector>

#include <stb/stb_image.h>

namespace {

constexpr int kDifferenceThreshold = 24;  // max channel difference that counts as "different"

struct Image {
  int width = 0;
  int height = 0;
  std::vector<unsigned char> rgb;
  const unsigned char* at(int x, int y) const {
    return &rgb[(static_cast<size_t>(y) * static_cast<size_t>(width) + static_cast<size_t>(x)) * 3];
  }
};

struct Box {
  int x0 = 0, y0 = 0, x1 = 0, y1 = 0;  // half-open
};

bool load(const char* path, Image& image) {
  int channels = 0;
  unsigned char* data = stbi_load(path, &image.width, &image.height, &channels, 3);
  if (!data) {
    std::fprintf(stderr, "png_check: %s: cannot read the image (%s)\n", path, stbi_failure_reason());
    return false;
  }
  image.rgb.assign(data, data + static_cast<size_t>(image.width) * static_cast<size_t>(image.height) * 3);
  stbi_image_free(data);
  return true;
}

int difference(const unsigned char* a, const unsigned char* b) {
  int largest = 0;
  for (int channel = 0; channel < 3; ++channel) largest = std::max(largest, std::abs(a[channel] - b[channel]));
  return largest;
}

bool is_foreground(const Image& image, int x, int y) {
  return difference(image.at(x, y), image.at(0, 0)) > kDifferenceThreshold;
}

Box foreground_box(const Image& image) {
  Box box{image.width, image.height, 0, 0};
  for (int y = 0; y < image.height; ++y)
    for (int x = 0; x < image.width; ++x)
      if (is_foreground(image, x, y)) {
        box.x0 = std::min(box.x0, x);
        box.y0 = std::min(box.y0, y);
        box.x1 = std::max(box.x1, x + 1);
        box.y1 = std::max(box.y1, y + 1);
      }
  return box;
}

int coverage(const char* path, double minimum, double maximum) {
  Image image;
  if (!load(path, image)) return 1;
  std::vector<int> luminance;
  for (int y = 0; y < image.height; ++y)
    for (int x = 0; x < image.width; ++x)
      if (is_foreground(image, x, y)) {
        const unsigned char* p = image.at(x, y);
        luminance.push_back((299 * p[0] + 587 * p[1] + 114 * p[2]) / 1000);
      }
  const double fraction =
      static_cast<double>(luminance.size()) / (static_cast<double>(image.width) * image.height);
  std::printf("%s: %dx%d, foreground %.1f%% (expected %.1f%%..%.1f%%)\n", path, image.width,
              image.height, 100.0 * fraction, 100.0 * minimum, 100.0 * maximum);
  if (fraction < minimum || fraction > maximum) {
    std::fprintf(stderr, "png_check: %s: foreground fraction %.3f outside [%.3f, %.3f]\n", path,
                 fraction, minimum, maximum);
    return 1;
  }
  std::sort(luminance.begin(), luminance.end());
  const int low = luminance[luminance.size() / 20];
  const int high = luminance[luminance.size() * 19 / 20];
  std::printf("%s: foreground luminance 5%%..95%% = %d..%d\n", path, low, high);
  if (high - low < 30) {
    std::fprintf(stderr, "png_check: %s: the foreground looks flat (luminance spread %d < 30)\n",
                 path, high - low);
    return 1;
  }
  return 0;
}

bool parse_region(const char* text, double region[4]) {
  return std::sscanf(text, "%lf,%lf,%lf,%lf", &region[0], &region[1], &region[2], &region[3]) == 4 &&
         region[0] < region[2] && region[1] < region[3];
}

int differ(const char* path_a, const char* path_b, const char* region_text, double minimum,
           double maximum) {
  Image a, b;
  if (!load(path_a, a) || !load(path_b, b)) return 1;
  if (a.width != b.width || a.height != b.height) {
    std::fprintf(stderr, "png_check: %s and %s differ in size\n", path_a, path_b);
    return 1;
  }
  double region[4];
  if (!parse_region(region_text, region)) {
    std::fprintf(stderr, "png_check: region \"%s\" is not x0,y0,x1,y1\n", region_text);
    return 1;
  }
  const Box face = foreground_box(a);
  if (face.x1 <= face.x0 || face.y1 <= face.y0) {
    std::fprintf(stderr, "png_check: %s has no foreground\n", path_a);
    return 1;
  }
  const int face_width = face.x1 - face.x0, face_height = face.y1 - face.y0;
  Box box;
  box.x0 = face.x0 + static_cast<int>(region[0] * face_width);
  box.x1 = face.x0 + static_cast<int>(region[2] * face_width);
  box.y0 = face.y0 + static_cast<int>(region[1] * face_height);
  box.y1 = face.y0 + static_cast<int>(region[3] * face_height);
  long changed = 0, total = 0;
  for (int y = std::max(box.y0, 0); y < std::min(box.y1, a.height); ++y)
    for (int x = std::max(box.x0, 0); x < std::min(box.x1, a.width); ++x) {
      ++total;
      if (difference(a.at(x, y), b.at(x, y)) > kDifferenceThreshold) ++changed;
    }
  const double fraction = total ? static_cast<double>(changed) / static_cast<double>(total) : 0.0;
  std::printf("%s vs %s: region [%d,%d)-[%d,%d) of face box [%d,%d)-[%d,%d): %.2f%% of %ld pixels "
              "differ (expected %.2f%%..%.2f%%)\n",
              path_a, path_b, box.x0, box.y0, box.x1, box.y1, face.x0, face.y0, face.x1, face.y1,
              100.0 * fraction, total, 100.0 * minimum, 100.0 * maximum);
  if (total == 0 || fraction < minimum || fraction > maximum) {
    std::fprintf(stderr, "png_check: changed fraction %.4f outside [%.4f, %.4f]\n", fraction,
                 minimum, maximum);
    return 1;
  }
  return 0;
}

int identical(const char* path_a, const char* path_b) {
  Image a, b;
  if (!load(path_a, a) || !load(path_b, b)) return 1;
  if (a.width != b.width || a.height != b.height || a.rgb != b.rgb) {
    long differing = 0;
    if (a.rgb.size() == b.rgb.size())
      for (size_t i = 0; i < a.rgb.size(); ++i) differing += a.rgb[i] != b.rgb[i];
    std::fprintf(stderr, "png_check: %s and %s are not identical (%ld bytes differ)\n", path_a,
                 path_b, differing);
    return 1;
  }
  std::printf("%s and %s are identical\n", path_a, path_b);
  return 0;
}

int foreground(const char* path, const char* region_text, double minimum, double maximum) {
  Image image;
  if (!load(path, image)) return 1;
  double region[4];
  if (!parse_region(region_text, region)) {
    std::fprintf(stderr, "png_check: region \"%s\" is not x0,y0,x1,y1\n", region_text);
    return 1;
  }
  const int x0 = static_cast<int>(region[0] * image.width), x1 = static_cast<int>(region[2] * image.width);
  const int y0 = static_cast<int>(region[1] * image.height), y1 = static_cast<int>(region[3] * image.height);
  long count = 0, total = 0;
  for (int y = std::max(y0, 0); y < std::min(y1, image.height); ++y)
    for (int x = std::max(x0, 0); x < std::min(x1, image.width); ++x) {
      ++total;
      count += is_foreground(image, x, y);
    }
  const double fraction = total ? static_cast<double>(count) / static_cast<double>(total) : 0.0;
  std::printf("%s: region [%d,%d)-[%d,%d): foreground %.2f%% (expected %.2f%%..%.2f%%)\n", path,
              x0, y0, x1, y1, 100.0 * fraction, 100.0 * minimum, 100.0 * maximum);
  if (total == 0 || fraction < minimum || fraction > maximum) {
    std::fprintf(stderr, "png_check: foreground fraction %.4f outside [%.4f, %.4f]\n", fraction,
                 minimum, maximum);
    return 1;
  }
  return 0;
}

int pixels(const char* path_a, const char* path_b, const char* region_text, long minimum,
           long maximum) {
  Image a, b;
  if (!load(path_a, a) || !load(path_b, b)) return 1;
  double region[4];
  if (a.width != b.width || a.height != b.height || !parse_region(region_text, region)) {
    std::fprintf(stderr, "png_check: sizes differ or region \"%s\" is not x0,y0,x1,y1\n",
                 region_text);
    return 1;
  }
  const int x0 = static_cast<int>(region[0] * a.width), x1 = static_cast<int>(region[2] * a.width);
  const int y0 = static_cast<int>(region[1] * a.height), y1 = static_cast<int>(region[3] * a.height);
  long count = 0;
  for (int y = std::max(y0, 0); y < std::min(y1, a.height); ++y)
    for (int x = std::max(x0, 0); x < std::min(x1, a.width); ++x)
      count += difference(a.at(x, y), b.at(x, y)) > kDifferenceThreshold;
  std::printf("%s vs %s: region [%d,%d)-[%d,%d): %ld pixels differ (expected %ld..%ld)\n", path_a,
              path_b, x0, y0, x1, y1, count, minimum, maximum);
  if (count < minimum || count > maximum) {
    std::fprintf(stderr, "png_check: %ld differing pixels outside [%ld, %ld]\n", count, minimum,
                 maximum);
    return 1;
  }
  return 0;
}

int tile(const char* sheet_path, const char* frame_path, int column, int row) {
  Image sheet, frame;
  if (!load(sheet_path, sheet) || !load(frame_path, frame)) return 1;
  const int x0 = column * frame.width, y0 = row * frame.height;
  if (x0 + frame.width > sheet.width || y0 + frame.height > sheet.height) {
    std::fprintf(stderr, "png_check: tile (%d, %d) of %dx%d is outside %s (%dx%d)\n", column, row,
                 frame.width, frame.height, sheet_path, sheet.width, sheet.height);
    return 1;
  }
  long off = 0;
  for (int y = 0; y < frame.height; ++y)
    for (int x = 0; x < frame.width; ++x) off += difference(sheet.at(x0 + x, y0 + y), frame.at(x, y)) > 2;
  std::printf("%s tile (%d, %d) vs %s: %ld pixels off\n", sheet_path, column, row, frame_path, off);
  return off == 0 ? 0 : 1;
}

int inside(const char* path_with, const char* path_without, long min_pixels,
           double min_fraction) {
  Image with, without;
  if (!load(path_with, with) || !load(path_without, without)) return 1;
  if (with.width != without.width || with.height != without.height) {
    std::fprintf(stderr, "png_check: %s and %s differ in size\n", path_with, path_without);
    return 1;
  }
  long added = 0, in_silhouette = 0;
  for (int y = 0; y < with.height; ++y)
    for (int x = 0; x < with.width; ++x) {
      if (difference(with.at(x, y), without.at(x, y)) <= kDifferenceThreshold) continue;
      ++added;
      in_silhouette += is_foreground(without, x, y);
    }
  const double fraction = added ? static_cast<double>(in_silhouette) / static_cast<double>(added) : 0.0;
  std::printf("%s adds %ld pixels to %s, %.1f%% inside its silhouette (expected >= %ld, >= %.1f%%)\n",
              path_with, added, path_without, 100.0 * fraction, min_pixels, 100.0 * min_fraction);
  if (added < min_pixels || fraction < min_fraction) {
    std::fprintf(stderr, "png_check: %ld added pixels, %.4f inside\n", added, fraction);
    return 1;
  }
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  const std::string mode = argc > 1 ? argv[1] : "";
  if (mode == "coverage" && argc == 5) return coverage(argv[2], std::atof(argv[3]), std::atof(argv[4]));
  if (mode == "differ" && argc == 7)
    return differ(argv[2], argv[3], argv[4], std::atof(argv[5]), std::atof(argv[6]));
  if (mode == "identical" && argc == 4) return identical(argv[2], argv[3]);
  if (mode == "foreground" && argc == 6)
    return foreground(argv[2], argv[3], std::atof(argv[4]), std::atof(argv[5]));
  if (mode == "tile" && argc == 6)
    return tile(argv[2], argv[3], std::atoi(argv[4]), std::atoi(argv[5]));
  if (mode == "pixels" && argc == 7)
    return pixels(argv[2], argv[3], argv[4], std::atol(argv[5]), std::atol(argv[6]));
  if (mode == "inside" && argc == 6)
    return inside(argv[2], argv[3], std::atol(argv[4]), std::atof(argv[5]));
  std::fprintf(stderr,
               "usage: png_check coverage IMAGE MIN MAX\n"
               "       png_check differ A B x0,y0,x1,y1 MIN MAX\n"
               "       png_check identical A B\n"
               "       png_check foreground IMAGE x0,y0,x1,y1 MIN MAX\n"
               "       png_check pixels A B x0,y0,x1,y1 MIN MAX\n"
               "       png_check tile SHEET FRAME COLUMN ROW\n"
               "       png_check inside WITH WITHOUT MIN_PIXELS MIN_FRACTION\n");
  return 2;
}
