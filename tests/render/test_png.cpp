// PNG through libpng: what write_png writes reads back (libpng's own reader) as the same
// pixels, atomically and never over a protected file.
#include "render/sphere_scene.hpp"

#include <pointjet/errors.hpp>
#include <pointjet/io.hpp>
#include <pointjet/render.hpp>

#include <gtest/gtest.h>
#include <png.h>

#include <filesystem>
#include <fstream>

namespace {

namespace fs = std::filesystem;

struct Folder {
  fs::path path = fs::temp_directory_path() / ("pj_render_png_" + std::to_string(::getpid()));
  Folder() { fs::create_directories(path); }
  ~Folder() {
    std::error_code ec;
    fs::remove_all(path, ec);
  }
};

pointjet::Image read_png(const std::string& path) {
  png_image png{};
  png.version = PNG_IMAGE_VERSION;
  if (!png_image_begin_read_from_file(&png, path.c_str())) ADD_FAILURE() << png.message;
  png.format = PNG_FORMAT_RGB;
  pointjet::Image im;
  im.width = int(png.width);
  im.height = int(png.height);
  im.rgb.resize(PNG_IMAGE_SIZE(png));
  if (!png_image_finish_read(&png, nullptr, im.rgb.data(), 0, nullptr))
    ADD_FAILURE() << png.message;
  return im;
}

TEST(RenderPng, RoundTripKeepsSizeAndEveryPixel) {
  Folder dir;
  pointjet::RenderParams p;
  p.width = 320;
  p.height = 200;
  const pointjet::Render r = pointjet::render_cloud(pjtest::sphere_cloud(4000), p);
  const std::string path = (dir.path / "sphere.png").string();
  pointjet::write_png(r.image, path);
  const pointjet::Image back = read_png(path);
  EXPECT_EQ(back.width, 320);
  EXPECT_EQ(back.height, 200);
  EXPECT_EQ(back.rgb, r.image.rgb);
  // Only the picture is left: the temporary file was renamed over it.
  EXPECT_EQ(std::distance(fs::directory_iterator(dir.path), fs::directory_iterator{}), 1);
}

TEST(RenderPng, NeverOverwritesAProtectedFileAndReportsAMissingFolder) {
  Folder dir;
  const std::string input = (dir.path / "in.ply").string();
  { std::ofstream(input) << "keep"; }
  pointjet::Image im;
  im.width = im.height = 16;
  im.rgb.assign(16 * 16 * 3, 7);
  EXPECT_THROW(pointjet::write_png(im, input, {input}), pointjet::InputError);
  std::ifstream in(input);
  std::string text;
  in >> text;
  EXPECT_EQ(text, "keep");
  EXPECT_THROW(pointjet::write_png(im, (dir.path / "no" / "x.png").string()), pointjet::InputError);
  im.rgb.pop_back();
  EXPECT_THROW(pointjet::write_png(im, (dir.path / "x.png").string()), pointjet::InputError);
}

}  // namespace
