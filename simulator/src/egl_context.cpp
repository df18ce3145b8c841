#include <EGL/egl.h>
#include <EGL/eglext.h>
#define GL_GLEXT_PROTOTYPES
#include <GL/glcorearb.h>
#include <sched.h>

#include <algorithm>
#include <cstdlib>
#include <cstring>
#include <stdexcept>
#include <string>
#include <vector>

#include "cropnav/simulator/renderer.hpp"

namespace cropnav::sim {

namespace {

bool has_extension(const char* list, const char* name) {
  if (list == nullptr) return false;
  const std::size_t n = std::strlen(name);
  for (const char* p = list; (p = std::strstr(p, name)) != nullptr; p += n) {
    if ((p == list || p[-1] == ' ') && (p[n] == ' ' || p[n] == '\0')) return true;
  }
  return false;
}

std::string egl_error_name(EGLint e) {
  switch (e) {
    case EGL_SUCCESS:
      return "EGL_SUCCESS";
    case EGL_NOT_INITIALIZED:
      return "EGL_NOT_INITIALIZED";
    case EGL_BAD_ACCESS:
      return "EGL_BAD_ACCESS";
    case EGL_BAD_ALLOC:
      return "EGL_BAD_ALLOC";
    case EGL_BAD_ATTRIBUTE:
      return "EGL_BAD_ATTRIBUTE";
    case EGL_BAD_CONFIG:
      return "EGL_BAD_CONFIG";
    case EGL_BAD_CONTEXT:
      return "EGL_BAD_CONTEXT";
    case EGL_BAD_DISPLAY:
      return "EGL_BAD_DISPLAY";
    case EGL_BAD_MATCH:
      return "EGL_BAD_MATCH";
    case EGL_BAD_PARAMETER:
      return "EGL_BAD_PARAMETER";
    default:
      return "EGL error " + std::to_string(e);
  }
}

struct Candidate {
  std::string name;
  EGLDisplay display;
};

// Initialises `display` and creates a current OpenGL 3.3 core context on it, without a surface.
// Returns an empty string on success, else why it failed.
std::string try_display(EGLDisplay display, EGLContext& context) {
  if (display == EGL_NO_DISPLAY) return "no display";
  EGLint major = 0, minor = 0;
  if (!eglInitialize(display, &major, &minor))
    return "eglInitialize: " + egl_error_name(eglGetError());
  if (!eglBindAPI(EGL_OPENGL_API)) return "eglBindAPI(OpenGL): " + egl_error_name(eglGetError());
  const char* extensions = eglQueryString(display, EGL_EXTENSIONS);
  if (!has_extension(extensions, "EGL_KHR_surfaceless_context")) {
    return "no EGL_KHR_surfaceless_context";
  }
  EGLConfig config = nullptr;
  EGLint count = 0;
  const EGLint pbuffer_attribs[] = {EGL_SURFACE_TYPE,
                                    EGL_PBUFFER_BIT,
                                    EGL_RENDERABLE_TYPE,
                                    EGL_OPENGL_BIT,
                                    EGL_RED_SIZE,
                                    8,
                                    EGL_GREEN_SIZE,
                                    8,
                                    EGL_BLUE_SIZE,
                                    8,
                                    EGL_NONE};
  const EGLint any_attribs[] = {EGL_SURFACE_TYPE, EGL_DONT_CARE, EGL_RENDERABLE_TYPE,
                                EGL_OPENGL_BIT, EGL_NONE};
  if (!eglChooseConfig(display, pbuffer_attribs, &config, 1, &count) || count < 1) {
    if (!eglChooseConfig(display, any_attribs, &config, 1, &count) || count < 1) {
      if (!has_extension(extensions, "EGL_KHR_no_config_context")) return "no OpenGL config";
      config = nullptr;  // EGL_NO_CONFIG_KHR
    }
  }
  const EGLint context_attribs[] = {EGL_CONTEXT_MAJOR_VERSION,
                                    3,
                                    EGL_CONTEXT_MINOR_VERSION,
                                    3,
                                    EGL_CONTEXT_OPENGL_PROFILE_MASK,
                                    EGL_CONTEXT_OPENGL_CORE_PROFILE_BIT,
                                    EGL_NONE};
  context = eglCreateContext(display, config, EGL_NO_CONTEXT, context_attribs);
  if (context == EGL_NO_CONTEXT) {
    return "eglCreateContext(OpenGL 3.3 core): " + egl_error_name(eglGetError());
  }
  if (!eglMakeCurrent(display, EGL_NO_SURFACE, EGL_NO_SURFACE, context)) {
    const std::string why = "eglMakeCurrent: " + egl_error_name(eglGetError());
    eglDestroyContext(display, context);
    context = EGL_NO_CONTEXT;
    return why;
  }
  return {};
}

// Mesa's llvmpipe reads LP_NUM_THREADS when its screen is created. Unless the user chose,
// give it twice the CPUs this process may run on: the rasteriser's tiles then balance better
// over the cores than with one thread per core (measured 5-10 % faster on 2 cores).
void choose_llvmpipe_threads() {
  if (std::getenv("LP_NUM_THREADS") != nullptr) return;
  cpu_set_t set;
  int cpus = 1;
  if (sched_getaffinity(0, sizeof set, &set) == 0) cpus = std::max(1, CPU_COUNT(&set));
  setenv("LP_NUM_THREADS", std::to_string(std::min(16, 2 * cpus)).c_str(), 0);
}

// Mesa's on-disk shader cache (default ~/.cache/mesa_shader_cache) is one directory shared by
// every process of the user, written by a background thread ("disk$0") in each process. Runs of
// a sweep or a test suite start by the dozen, cold in CI; those writer threads are the only
// non-main threads that allocate during a run, and a rare SIGSEGV inside malloc on a non-main
// arena points at them. Off, a run costs what a cold cache costs (about 0.17 s of CPU more
// than a warm one). Unless the user configured the cache (any of its variables, also the old
// MESA_GLSL_CACHE_* names), turn it off before Mesa creates its screen. See
// simulator/README.md, "Mesa's shader cache".
void choose_shader_cache() {
  for (const char* name : {"MESA_SHADER_CACHE_DISABLE", "MESA_SHADER_CACHE_DIR",
                           "MESA_GLSL_CACHE_DISABLE", "MESA_GLSL_CACHE_DIR"}) {
    if (std::getenv(name) != nullptr) return;
  }
  setenv("MESA_SHADER_CACHE_DISABLE", "true", 0);
}

}  // namespace

EglContext::EglContext(const std::string& requested_platform) {
  // CROPNAV_EGL_PLATFORM overrides the scenario (one machine's GPU, another's CI).
  const char* env_platform = std::getenv("CROPNAV_EGL_PLATFORM");
  const std::string platform =
      env_platform != nullptr && *env_platform != '\0' ? env_platform : requested_platform;
  if (platform != "auto" && platform != "device" && platform != "surfaceless" &&
      platform != "default") {
    throw std::runtime_error("sim backend: EGL platform '" + platform +
                             "' (CROPNAV_EGL_PLATFORM or backend.params.egl_platform) is not one "
                             "of auto, device, surfaceless, default");
  }
  // Both before the first EGL call: Mesa reads them when it creates its screen, and no Mesa
  // thread exists yet to read the environment while it changes.
  choose_llvmpipe_threads();
  choose_shader_cache();
  const char* client = eglQueryString(EGL_NO_DISPLAY, EGL_EXTENSIONS);
  auto get_platform_display = reinterpret_cast<PFNEGLGETPLATFORMDISPLAYEXTPROC>(
      eglGetProcAddress("eglGetPlatformDisplayEXT"));
  std::vector<Candidate> gpu_devices, software_devices, surfaceless, fallback;
  // GPU devices without a display: EGL_EXT_device_enumeration lists them (the NVIDIA driver
  // through libglvnd, Mesa's DRM render nodes and its software device),
  // EGL_EXT_platform_device opens one as EGL_PLATFORM_DEVICE_EXT.
  if (get_platform_display != nullptr && has_extension(client, "EGL_EXT_platform_device") &&
      (has_extension(client, "EGL_EXT_device_enumeration") ||
       has_extension(client, "EGL_EXT_device_base"))) {
    auto query_devices =
        reinterpret_cast<PFNEGLQUERYDEVICESEXTPROC>(eglGetProcAddress("eglQueryDevicesEXT"));
    auto query_device_string = reinterpret_cast<PFNEGLQUERYDEVICESTRINGEXTPROC>(
        eglGetProcAddress("eglQueryDeviceStringEXT"));
    EGLDeviceEXT devices[16];
    EGLint count = 0;
    if (query_devices != nullptr && query_devices(16, devices, &count)) {
      for (EGLint k = 0; k < count; ++k) {
        const char* ext =
            query_device_string ? query_device_string(devices[k], EGL_EXTENSIONS) : nullptr;
        const bool software = has_extension(ext, "EGL_MESA_device_software");
        const bool nvidia = has_extension(ext, "EGL_NV_device_cuda");
        Candidate c{"device " + std::to_string(k) +
                        (software ? " (software)"
                         : nvidia ? " (NVIDIA)"
                                  : ""),
                    get_platform_display(EGL_PLATFORM_DEVICE_EXT, devices[k], nullptr)};
        if (software) {
          software_devices.push_back(c);
        } else if (nvidia) {
          gpu_devices.insert(gpu_devices.begin(), c);  // NVIDIA before other GPUs
        } else {
          gpu_devices.push_back(c);
        }
      }
    }
  }
  if (get_platform_display != nullptr && has_extension(client, "EGL_MESA_platform_surfaceless")) {
    surfaceless.push_back({"surfaceless", get_platform_display(EGL_PLATFORM_SURFACELESS_MESA,
                                                               EGL_DEFAULT_DISPLAY, nullptr)});
  }
  fallback.push_back({"default display", eglGetDisplay(EGL_DEFAULT_DISPLAY)});

  std::vector<Candidate> order;
  auto append = [&](const std::vector<Candidate>& v) {
    order.insert(order.end(), v.begin(), v.end());
  };
  if (platform == "device") {
    append(gpu_devices);
    append(software_devices);
  } else if (platform == "surfaceless") {
    append(surfaceless);
  } else if (platform == "default") {
    append(fallback);
  } else {
    // A real GPU first; Mesa's surfaceless platform is the CPU-only path (CI).
    append(gpu_devices);
    append(surfaceless);
    append(software_devices);
    append(fallback);
  }
  std::string tried;
  for (const Candidate& c : order) {
    EGLContext context = EGL_NO_CONTEXT;
    const std::string why = try_display(c.display, context);
    if (why.empty()) {
      display_ = c.display;
      context_ = context;
      description_ = "EGL " + c.name + "; " +
                     reinterpret_cast<const char*>(glGetString(GL_VENDOR)) + " / " +
                     reinterpret_cast<const char*>(glGetString(GL_RENDERER)) + " / " +
                     reinterpret_cast<const char*>(glGetString(GL_VERSION));
      return;
    }
    tried += (tried.empty() ? "" : "; ") + c.name + ": " + why;
  }
  throw std::runtime_error("sim backend: no headless OpenGL 3.3 context (egl_platform '" +
                           platform + "'); tried " + (tried.empty() ? "nothing" : tried) +
                           ". Install Mesa's EGL (libegl-mesa0) or an NVIDIA driver.");
}

EglContext::~EglContext() {
  // The display stays initialised: other contexts in this process may share it, and EGL does
  // not reference-count eglInitialize.
  if (context_ != nullptr) {
    eglMakeCurrent(display_, EGL_NO_SURFACE, EGL_NO_SURFACE, EGL_NO_CONTEXT);
    eglDestroyContext(display_, context_);
  }
}

void EglContext::make_current() const {
  if (eglGetCurrentContext() == context_) return;
  eglBindAPI(EGL_OPENGL_API);
  if (!eglMakeCurrent(display_, EGL_NO_SURFACE, EGL_NO_SURFACE, context_)) {
    throw std::runtime_error("sim backend: eglMakeCurrent failed: " +
                             egl_error_name(eglGetError()));
  }
}

}  // namespace cropnav::sim
