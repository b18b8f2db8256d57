// Offscreen rendering to PNG (skipped where no EGL surfaceless context can be made).
#include <gtest/gtest.h>

#include <filesystem>
#include <set>
#include <fstream>

#include "nudge/physics/render.hpp"
#include "nudge/slaves/physics_scene.hpp"
#include "physics_test_util.hpp"

namespace nudge::physics {
namespace {

TEST(Render, WritesANonEmptyPngOfTheScene) {
  if (!offscreen_rendering_available()) GTEST_SKIP() << "no EGL surfaceless context here";
  const auto s = test::scene();
  MujocoSlave slave(test::robot(s), slaves::physics_options(s));
  slave.reset(s.q_home, test::object_rest(s));
  OffscreenRenderer renderer(slave, 320, 240);
  const Image img = renderer.render(slave, 320, 240, RenderCamera{});
  ASSERT_EQ(img.rgb.size(), 320u * 240u * 3u);
  // A real picture: many distinct colours, not a cleared buffer.
  std::set<int> colours;
  for (std::size_t i = 0; i < img.rgb.size(); i += 3 * 7)
    colours.insert(img.rgb[i] << 16 | img.rgb[i + 1] << 8 | img.rgb[i + 2]);
  EXPECT_GT(colours.size(), 50u);
  // The block's wood colour appears somewhere (the camera frames it).
  int wood = 0;
  for (std::size_t i = 0; i < img.rgb.size(); i += 3)
    if (img.rgb[i] > img.rgb[i + 2] + 60 && img.rgb[i + 1] > img.rgb[i + 2] + 20 && img.rgb[i] > 120) ++wood;
  EXPECT_GT(wood, 20);

  const auto path = std::filesystem::temp_directory_path() / "nudge_physics_render_test.png";
  render_png(slave, path.string(), 320, 240);
  std::ifstream f(path, std::ios::binary);
  char sig[8] = {};
  f.read(sig, 8);
  EXPECT_EQ(std::string(sig + 1, 3), "PNG");
  EXPECT_GT(std::filesystem::file_size(path), 2000u);
  std::filesystem::remove(path);
  EXPECT_FALSE(renderer.backend().empty());
}

}  // namespace
}  // namespace nudge::physics
