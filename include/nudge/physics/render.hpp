#pragma once
// Offscreen rendering of the MuJoCo scene to PNG without a display: an EGL surfaceless
// context (Mesa; no OSMesa fallback, MuJoCo 2.2 cannot load GL from one). Not real-time (a 640×480 frame takes ~30 ms
// on llvmpipe); use it for snapshots in reports and for inspection.
#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "nudge/math/types.hpp"

namespace nudge::physics {

class MujocoSlave;

// A free camera looking at `lookat` from `distance`, azimuth about +z from +x (deg) and
// elevation (deg, negative = from above). The default frames arm, table and block.
struct RenderCamera {
  Vec3 lookat_m{0.4, 0.0, 0.25};
  double distance_m = 1.7;
  double azimuth_deg = 150.0;
  double elevation_deg = -24.0;
};

struct Image {
  int width = 0, height = 0;
  std::vector<std::uint8_t> rgb;  // row-major, top row first, 3 bytes a pixel
};

// Owns a GL context and MuJoCo's render context for one model; reusable across frames.
class OffscreenRenderer {
 public:
  // Throws std::runtime_error when no EGL surfaceless context can be made.
  OffscreenRenderer(const MujocoSlave& slave, int max_width, int max_height);
  ~OffscreenRenderer();
  OffscreenRenderer(const OffscreenRenderer&) = delete;
  OffscreenRenderer& operator=(const OffscreenRenderer&) = delete;

  Image render(const MujocoSlave& slave, int width, int height, const RenderCamera& camera);
  const std::string& backend() const noexcept;  // "egl"

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

// Writes 8-bit RGB PNG (libpng). Throws std::runtime_error on I/O errors.
void write_png(const Image& image, const std::string& path);

// Reads a PNG (any bit depth or colour type, converted to 8-bit RGB). Throws
// std::runtime_error when the file is missing or not a valid PNG.
Image read_png(const std::string& path);

// One snapshot of the slave's current state. Throws std::runtime_error on failure.
void render_png(const MujocoSlave& slave, const std::string& path, int width = 800, int height = 600,
                const RenderCamera& camera = RenderCamera{});

// Whether an offscreen GL context can be created here (for tests to skip cleanly).
bool offscreen_rendering_available();

}  // namespace nudge::physics
