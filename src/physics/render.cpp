#include "nudge/physics/render.hpp"

#include "mujoco_error.hpp"

#include <EGL/egl.h>
#include <EGL/eglext.h>
#include <mujoco/mujoco.h>
#include <png.h>

#include <algorithm>
#include <cstring>
#include <stdexcept>

#include "nudge/physics/mujoco_slave.hpp"

#ifndef EGL_PLATFORM_SURFACELESS_MESA
#define EGL_PLATFORM_SURFACELESS_MESA 0x31DD
#endif

namespace nudge::physics {
namespace {

// A current offscreen GL context: EGL on Mesa's surfaceless platform (no display, no
// pbuffer needed: MuJoCo renders into its own framebuffer object). There is no OSMesa
// fallback: MuJoCo 2.2's GL loader cannot load GL from an OSMesa context ("gladLoadGL
// error", then MuJoCo exits the process), and linking libOSMesa cost every nudge process
// ~95 ms at start-up for loading libLLVM.
class GlContext {
 public:
  GlContext(int /*width*/, int /*height*/) {
    if (try_egl()) return;
    throw std::runtime_error(
        "offscreen rendering: no EGL surfaceless context (install libegl-mesa0 and libgl1-mesa-dri)");
  }
  ~GlContext() {
    if (egl_ctx_ != EGL_NO_CONTEXT) {
      eglMakeCurrent(egl_dpy_, EGL_NO_SURFACE, EGL_NO_SURFACE, EGL_NO_CONTEXT);
      eglDestroyContext(egl_dpy_, egl_ctx_);
    }
    if (egl_dpy_ != EGL_NO_DISPLAY) eglTerminate(egl_dpy_);
  }
  GlContext(const GlContext&) = delete;
  GlContext& operator=(const GlContext&) = delete;
  const std::string& backend() const { return backend_; }

 private:
  bool try_egl() {
    auto get_platform_display =
        reinterpret_cast<PFNEGLGETPLATFORMDISPLAYEXTPROC>(eglGetProcAddress("eglGetPlatformDisplayEXT"));
    if (!get_platform_display) return false;
    egl_dpy_ = get_platform_display(EGL_PLATFORM_SURFACELESS_MESA, EGL_DEFAULT_DISPLAY, nullptr);
    if (egl_dpy_ == EGL_NO_DISPLAY) return false;
    EGLint major = 0, minor = 0;
    if (!eglInitialize(egl_dpy_, &major, &minor)) {
      egl_dpy_ = EGL_NO_DISPLAY;
      return false;
    }
    const EGLint attribs[] = {EGL_RED_SIZE,  8,  EGL_GREEN_SIZE,   8, EGL_BLUE_SIZE,       8,
                              EGL_ALPHA_SIZE, 8, EGL_DEPTH_SIZE, 24, EGL_STENCIL_SIZE, 8,
                              EGL_RENDERABLE_TYPE, EGL_OPENGL_BIT, EGL_SURFACE_TYPE, EGL_PBUFFER_BIT, EGL_NONE};
    EGLConfig config = nullptr;
    EGLint n = 0;
    if (!eglChooseConfig(egl_dpy_, attribs, &config, 1, &n) || n < 1) return fail_egl();
    if (!eglBindAPI(EGL_OPENGL_API)) return fail_egl();
    egl_ctx_ = eglCreateContext(egl_dpy_, config, EGL_NO_CONTEXT, nullptr);  // compatibility profile
    if (egl_ctx_ == EGL_NO_CONTEXT) return fail_egl();
    if (!eglMakeCurrent(egl_dpy_, EGL_NO_SURFACE, EGL_NO_SURFACE, egl_ctx_)) {
      eglDestroyContext(egl_dpy_, egl_ctx_);
      egl_ctx_ = EGL_NO_CONTEXT;
      return fail_egl();
    }
    backend_ = "egl";
    return true;
  }
  bool fail_egl() {
    eglTerminate(egl_dpy_);
    egl_dpy_ = EGL_NO_DISPLAY;
    return false;
  }
  EGLDisplay egl_dpy_ = EGL_NO_DISPLAY;
  EGLContext egl_ctx_ = EGL_NO_CONTEXT;
  std::string backend_;
};

}  // namespace

struct OffscreenRenderer::Impl {
  GlContext gl;
  const mjModel* m;
  mjData* scratch = nullptr;
  mjvScene scene;
  mjvOption option;
  mjrContext context;
  int max_w, max_h;

  Impl(const MujocoSlave& slave, int w, int h) : gl(w, h), m(slave.mj_model()), max_w(w), max_h(h) {
    mjv_defaultScene(&scene);
    mjv_defaultOption(&option);
    mjr_defaultContext(&context);
    // mjr_makeContext raises a MuJoCo fatal error when the GL context lacks what it needs:
    // that becomes this exception instead of the process exiting (mujoco_error.hpp).
    detail::MujocoErrorTrap trap;
    if (!detail::guarded(trap, [&] {
          scratch = mj_makeData(m);
          if (!scratch) return;
          mjv_makeScene(m, &scene, 2000);
          mjr_makeContext(m, &context, mjFONTSCALE_100);
          mjr_setBuffer(mjFB_OFFSCREEN, &context);
        })) {
      release();
      throw std::runtime_error(std::string("offscreen rendering: MuJoCo: ") + trap.message);
    }
    if (!scratch) throw std::runtime_error("offscreen rendering: cannot allocate mjData");
    if (context.currentBuffer != mjFB_OFFSCREEN) {
      release();
      throw std::runtime_error("offscreen rendering: MuJoCo has no offscreen framebuffer in this GL context");
    }
  }
  ~Impl() { release(); }
  void release() {
    mjr_freeContext(&context);
    mjv_freeScene(&scene);
    if (scratch) mj_deleteData(scratch);
    scratch = nullptr;
  }
};

OffscreenRenderer::OffscreenRenderer(const MujocoSlave& slave, int max_width, int max_height) {
  if (max_width < 1 || max_height < 1 || max_width > 1920 || max_height > 1080)
    throw std::invalid_argument("offscreen rendering: image size must be within 1..1920 x 1..1080");
  impl_ = std::make_unique<Impl>(slave, max_width, max_height);
}

OffscreenRenderer::~OffscreenRenderer() = default;

const std::string& OffscreenRenderer::backend() const noexcept { return impl_->gl.backend(); }

Image OffscreenRenderer::render(const MujocoSlave& slave, int width, int height, const RenderCamera& camera) {
  Impl& r = *impl_;
  if (slave.mj_model() != r.m) throw std::invalid_argument("offscreen rendering: renderer made for another slave");
  if (width < 1 || height < 1 || width > r.max_w || height > r.max_h)
    throw std::invalid_argument("offscreen rendering: image larger than the renderer's maximum");
  // Render a copy with fresh kinematics so the picture shows state().q exactly.
  std::vector<std::uint8_t> flipped(static_cast<std::size_t>(width) * static_cast<std::size_t>(height) * 3);
  mjvCamera cam;
  mjv_defaultCamera(&cam);
  cam.type = mjCAMERA_FREE;
  for (int i = 0; i < 3; ++i) cam.lookat[i] = camera.lookat_m[i];
  cam.distance = camera.distance_m;
  cam.azimuth = camera.azimuth_deg;
  cam.elevation = camera.elevation_deg;
  const mjrRect viewport{0, 0, width, height};
  detail::guarded_or_throw("offscreen rendering", [&] {
    mj_copyData(r.scratch, r.m, slave.mj_data());
    mj_forward(r.m, r.scratch);
    mjv_updateScene(r.m, r.scratch, &r.option, nullptr, &cam, mjCAT_ALL, &r.scene);
    mjr_render(viewport, &r.scene, &r.context);
    mjr_readPixels(flipped.data(), nullptr, viewport, &r.context);
  });
  Image img;
  img.width = width;
  img.height = height;
  // OpenGL returns the bottom row first.
  img.rgb.resize(flipped.size());
  const std::size_t row = static_cast<std::size_t>(width) * 3;
  for (int y = 0; y < height; ++y)
    std::memcpy(img.rgb.data() + static_cast<std::size_t>(y) * row,
                flipped.data() + static_cast<std::size_t>(height - 1 - y) * row, row);
  return img;
}

void write_png(const Image& image, const std::string& path) {
  if (image.width < 1 || image.height < 1 ||
      image.rgb.size() != static_cast<std::size_t>(image.width) * static_cast<std::size_t>(image.height) * 3)
    throw std::invalid_argument("write_png: image size and pixel buffer disagree");
  png_image png;
  std::memset(&png, 0, sizeof png);
  png.version = PNG_IMAGE_VERSION;
  png.width = static_cast<png_uint_32>(image.width);
  png.height = static_cast<png_uint_32>(image.height);
  png.format = PNG_FORMAT_RGB;
  if (!png_image_write_to_file(&png, path.c_str(), 0, image.rgb.data(), image.width * 3, nullptr)) {
    const std::string msg = png.message;
    png_image_free(&png);
    throw std::runtime_error("write_png: cannot write '" + path + "': " + msg);
  }
}

Image read_png(const std::string& path) {
  png_image png;
  std::memset(&png, 0, sizeof png);
  png.version = PNG_IMAGE_VERSION;
  if (!png_image_begin_read_from_file(&png, path.c_str()))
    throw std::runtime_error("read_png: cannot read '" + path + "': " + png.message);
  png.format = PNG_FORMAT_RGB;
  Image img;
  img.width = static_cast<int>(png.width);
  img.height = static_cast<int>(png.height);
  img.rgb.resize(PNG_IMAGE_SIZE(png));
  if (!png_image_finish_read(&png, nullptr, img.rgb.data(), 0, nullptr)) {
    const std::string msg = png.message;
    png_image_free(&png);
    throw std::runtime_error("read_png: cannot decode '" + path + "': " + msg);
  }
  return img;
}

void render_png(const MujocoSlave& slave, const std::string& path, int width, int height,
                const RenderCamera& camera) {
  OffscreenRenderer renderer(slave, width, height);
  write_png(renderer.render(slave, width, height, camera), path);
}

bool offscreen_rendering_available() {
  try {
    GlContext gl(4, 4);
    return true;
  } catch (const std::exception&) {
    return false;
  }
}

}  // namespace nudge::physics
