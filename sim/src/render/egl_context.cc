#include <EGL/egl.h>
#include <EGL/eglext.h>

#include <cstdio>
#include <cstdlib>
#include <map>
#include <mutex>
#include <stdexcept>
#include <string>
#include <vector>

#include "gl_backends.h"

namespace silbench::sim::render {
namespace {

bool HasWord(const char* list, const std::string& word) {
  if (list == nullptr) return false;
  const std::string s = std::string(" ") + list + " ";
  return s.find(" " + word + " ") != std::string::npos;
}

template <typename F>
F Proc(const char* name) {
  return reinterpret_cast<F>(eglGetProcAddress(name));
}

// The EGL devices (EGL_EXT_device_enumeration) and which of them are GPUs.
struct Devices {
  std::vector<EGLDeviceEXT> all;
  std::vector<bool> gpu;
};

Devices ListDevices() {
  Devices d;
  const char* client = eglQueryString(EGL_NO_DISPLAY, EGL_EXTENSIONS);
  if (!HasWord(client, "EGL_EXT_platform_device")) return d;
  auto query = Proc<PFNEGLQUERYDEVICESEXTPROC>("eglQueryDevicesEXT");
  auto describe = Proc<PFNEGLQUERYDEVICESTRINGEXTPROC>("eglQueryDeviceStringEXT");
  if (query == nullptr || describe == nullptr) return d;
  EGLint n = 0;
  if (!query(0, nullptr, &n) || n <= 0) return d;
  d.all.resize(static_cast<std::size_t>(n));
  if (!query(n, d.all.data(), &n)) return {};
  d.all.resize(static_cast<std::size_t>(n));
  for (EGLDeviceEXT dev : d.all) {
    d.gpu.push_back(!HasWord(describe(dev, EGL_EXTENSIONS), "EGL_MESA_device_software"));
  }
  return d;
}

// eglTerminate would end every context on the display (EGL gives one display per device to the
// whole process): displays are counted and terminated with their last context.
std::mutex display_mutex;
std::map<EGLDisplay, int> display_users;

class EglContext final : public GlContext {
 public:
  EglContext() {
    auto platform_display = Proc<PFNEGLGETPLATFORMDISPLAYEXTPROC>("eglGetPlatformDisplayEXT");
    if (platform_display == nullptr) {
      throw std::runtime_error(
          "EGL: eglGetPlatformDisplayEXT is missing (libEGL without "
          "EGL_EXT_platform_base)");
    }
    const Devices devices = ListDevices();
    int pick = -1;
    if (const char* env = std::getenv("SILBENCH_EGL_DEVICE"); env != nullptr && *env != '\0') {
      char* end = nullptr;
      const long i = std::strtol(env, &end, 10);
      if (*end != '\0' || i < 0 || i >= static_cast<long>(devices.all.size())) {
        throw std::runtime_error("EGL: SILBENCH_EGL_DEVICE=" + std::string(env) +
                                 " is not a device index (the platform lists " +
                                 std::to_string(devices.all.size()) + ", from 0)");
      }
      pick = static_cast<int>(i);
    } else {
      for (std::size_t i = 0; i < devices.all.size() && pick < 0; ++i) {
        if (devices.gpu[i]) pick = static_cast<int>(i);
      }
    }
    if (pick >= 0) {
      display_ = platform_display(EGL_PLATFORM_DEVICE_EXT,
                                  devices.all[static_cast<std::size_t>(pick)], nullptr);
      name_ = "egl (device " + std::to_string(pick) + ")";
    } else {
      const char* client = eglQueryString(EGL_NO_DISPLAY, EGL_EXTENSIONS);
      if (!HasWord(client, "EGL_MESA_platform_surfaceless")) {
        throw std::runtime_error(
            "EGL: no GPU device and no EGL_MESA_platform_surfaceless "
            "(install libegl-mesa0 for software rendering)");
      }
      display_ = platform_display(EGL_PLATFORM_SURFACELESS_MESA, EGL_DEFAULT_DISPLAY, nullptr);
      name_ = "egl (surfaceless)";
    }
    if (display_ == EGL_NO_DISPLAY) throw Fail("cannot open the display");
    EGLint major = 0, minor = 0;
    if (!eglInitialize(display_, &major, &minor)) throw Fail("eglInitialize failed");
    {
      std::lock_guard<std::mutex> lock(display_mutex);
      ++display_users[display_];
    }
    try {
      Create();
    } catch (...) {
      Release();
      throw;
    }
  }

  ~EglContext() override {
    if (eglGetCurrentContext() == context_) {
      eglMakeCurrent(display_, EGL_NO_SURFACE, EGL_NO_SURFACE, EGL_NO_CONTEXT);
    }
    eglDestroyContext(display_, context_);
    Release();
  }

  void MakeCurrent() override {
    if (eglGetCurrentContext() == context_) return;
    if (!eglMakeCurrent(display_, EGL_NO_SURFACE, EGL_NO_SURFACE, context_)) {
      throw Fail("eglMakeCurrent failed");
    }
  }

  void* ProcAddress(const char* name) const override {
    return reinterpret_cast<void*>(eglGetProcAddress(name));
  }

  std::string BackendName() const override { return name_; }

  std::string Description() const override {
    auto get = reinterpret_cast<PFNGLGETSTRINGPROC_LOCAL>(eglGetProcAddress("glGetString"));
    const auto* renderer = get ? reinterpret_cast<const char*>(get(kRenderer)) : nullptr;
    const auto* version = get ? reinterpret_cast<const char*>(get(kVersion)) : nullptr;
    return "EGL " + name_.substr(4) + ": " + (renderer ? renderer : "?") + ", " +
           (version ? version : "?");
  }

 private:
  using PFNGLGETSTRINGPROC_LOCAL = const unsigned char* (*)(unsigned int);
  static constexpr unsigned int kRenderer = 0x1F01;  // GL_RENDERER
  static constexpr unsigned int kVersion = 0x1F02;   // GL_VERSION

  std::runtime_error Fail(const std::string& what) const {
    char code[16];
    std::snprintf(code, sizeof code, "0x%04X", static_cast<unsigned>(eglGetError()));
    return std::runtime_error(name_ + ": " + what + " (EGL error " + code + ")");
  }

  void Create() {
    if (!HasWord(eglQueryString(display_, EGL_EXTENSIONS), "EGL_KHR_surfaceless_context")) {
      throw Fail("the display has no EGL_KHR_surfaceless_context");
    }
    if (!eglBindAPI(EGL_OPENGL_API)) throw Fail("eglBindAPI(EGL_OPENGL_API) failed");
    const EGLint config_attribs[] = {EGL_SURFACE_TYPE, EGL_PBUFFER_BIT, EGL_RENDERABLE_TYPE,
                                     EGL_OPENGL_BIT, EGL_NONE};
    EGLConfig config = nullptr;
    EGLint configs = 0;
    if (!eglChooseConfig(display_, config_attribs, &config, 1, &configs) || configs < 1) {
      throw Fail("no OpenGL config");
    }
    const EGLint context_attribs[] = {EGL_CONTEXT_MAJOR_VERSION,
                                      3,
                                      EGL_CONTEXT_MINOR_VERSION,
                                      3,
                                      EGL_CONTEXT_OPENGL_PROFILE_MASK,
                                      EGL_CONTEXT_OPENGL_CORE_PROFILE_BIT,
                                      EGL_NONE};
    context_ = eglCreateContext(display_, config, EGL_NO_CONTEXT, context_attribs);
    if (context_ == EGL_NO_CONTEXT) throw Fail("cannot create an OpenGL 3.3 core context");
    MakeCurrent();
  }

  void Release() {
    std::lock_guard<std::mutex> lock(display_mutex);
    if (--display_users[display_] == 0) {
      display_users.erase(display_);
      eglTerminate(display_);
    }
  }

  EGLDisplay display_ = EGL_NO_DISPLAY;
  EGLContext context_ = EGL_NO_CONTEXT;
  std::string name_;
};

}  // namespace

std::unique_ptr<GlContext> CreateEglContext() { return std::make_unique<EglContext>(); }

bool EglGpuAvailable() {
  static const bool available = [] {
    const Devices d = ListDevices();
    for (bool gpu : d.gpu) {
      if (gpu) return true;
    }
    return false;
  }();
  return available;
}

}  // namespace silbench::sim::render
