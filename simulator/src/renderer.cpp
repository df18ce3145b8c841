#define GL_GLEXT_PROTOTYPES
#include "cropnav/simulator/renderer.hpp"

#include <GL/glcorearb.h>

#include <algorithm>
#include <array>
#include <chrono>
#include <cmath>
#include <cstring>
#include <functional>
#include <stdexcept>
#include <string>
#include <vector>

#if defined(__x86_64__) || defined(__i386__)
#include <immintrin.h>
#endif

#include "cropnav/core/camera_model.hpp"
#include "cropnav/simulator/rng.hpp"
#include "ground.hpp"
#include "plant_mesh.hpp"

namespace cropnav::sim {

namespace {

constexpr double kChunkM = 1.0;  // side of a culling chunk
// Side of the shadow map of a camera view and of the top view. llvmpipe's cost is per
// fragment: the depth pass only rasterises the casters, the lookup is four bilinear taps.
constexpr int kCameraShadowPx = 512;
constexpr int kTopdownShadowPx = 2048;
// Cast shadows are drawn on ground within this distance of the camera (xy), so a camera that
// sees to the horizon does not spread the map over 30 m.
constexpr double kShadowRangeM = 8.0;

// Lighting per vertex (Gouraud), split into the part the sun gives and the rest, so the
// fragment shader only scales the sun's part by the shadow lookup: the software rasteriser's
// cost is per fragment. Soil is lit from above only, thin leaves from either side. Soil
// vertices carry the weight of the fine texture in their normal's length (1 + weight).
const char* kVertexShader = R"(
layout(location = 0) in vec3 a_pos;
layout(location = 1) in vec3 a_normal;
layout(location = 2) in vec3 a_color;
uniform mat4 u_clip_from_local;  // applied to (world position - u_origin)
uniform vec3 u_origin;
uniform vec3 u_sun;
uniform vec3 u_ambient_rgb;  // light that is not direct sun (sky), exposure included
uniform vec3 u_direct_rgb;   // direct sun (overcast: the sky's directional share)
uniform int u_overcast;
out vec3 v_ambient;
out vec3 v_direct;
#ifdef SHADOWS
uniform mat4 u_shadow_from_local;
out vec3 v_shadow;
#endif
#ifdef TEXTURE
uniform vec2 u_uv_offset;
uniform float u_uv_per_m;
uniform float u_texture;
out vec2 v_uv;
out float v_texture;
#endif
void main() {
  float len = length(a_normal);
  vec3 n = a_normal / len;
  vec3 local = a_pos - u_origin;
#ifdef SOIL
  float d = max(dot(n, u_sun), 0.0);
  float sky = 0.5 + 0.5 * n.z;
#else
  float d = abs(dot(n, u_sun));
  float sky = 0.5 + 0.5 * abs(n.z);
#endif
  v_ambient = a_color * u_ambient_rgb;
  v_direct = a_color * u_direct_rgb * (u_overcast == 1 ? sky : d);
#ifdef SHADOWS
  v_shadow = (u_shadow_from_local * vec4(local, 1.0)).xyz;
#endif
#ifdef TEXTURE
  v_uv = local.xy * u_uv_per_m + u_uv_offset;
  v_texture = u_texture * (len - 1.0);
#endif
  gl_Position = u_clip_from_local * vec4(local, 1.0);
}
)";

const char* kFragmentShader = R"(
in vec3 v_ambient;
in vec3 v_direct;
out vec4 o_color;
#ifdef SHADOWS
uniform sampler2DShadow u_shadow_map;
uniform float u_shadow_texel;
in vec3 v_shadow;
#endif
#ifdef TEXTURE
uniform sampler2D u_detail;
in vec2 v_uv;
in float v_texture;
#endif
void main() {
  vec3 direct = v_direct;
#ifdef SHADOWS
#ifdef SOFT_SHADOWS
  // Four bilinear depth comparisons 1.5 texels apart: a soft edge about three texels wide.
  float t = 0.75 * u_shadow_texel;
  float lit = 0.25 * (texture(u_shadow_map, v_shadow + vec3(-t, -t, 0.0)) +
                      texture(u_shadow_map, v_shadow + vec3(t, -t, 0.0)) +
                      texture(u_shadow_map, v_shadow + vec3(-t, t, 0.0)) +
                      texture(u_shadow_map, v_shadow + vec3(t, t, 0.0)));
#else
  // One bilinear depth comparison (2x2 PCF): the edge is smooth over one texel.
  float lit = texture(u_shadow_map, v_shadow);
#endif
  direct *= lit;
#endif
  vec3 c = v_ambient + direct;
#ifdef TEXTURE
  c *= 1.0 + v_texture * (2.0 * texture(u_detail, v_uv).r - 1.0);
#endif
  o_color = vec4(c, 1.0);
}
)";

// The shadow map's depth pass: positions only.
const char* kDepthVertexShader = R"(
layout(location = 0) in vec3 a_pos;
uniform mat4 u_clip_from_local;
uniform vec3 u_origin;
void main() { gl_Position = u_clip_from_local * vec4(a_pos - u_origin, 1.0); }
)";
const char* kDepthFragmentShader = R"(
void main() {}
)";

struct Chunk {
  Aabb box;
  GLint first = 0;  // first index (terrain; each plant chunk has a buffer of its own)
  GLsizei count = 0;
};

// Chunks laid out on a regular grid of cells, so a frame visits only the cells under its
// view instead of every chunk of the field.
struct ChunkGrid {
  double x0_m = 0.0, y0_m = 0.0, cell_m = 1.0;
  int nx = 0, ny = 0;
  std::vector<int> chunk_at;  // per cell (row-major), index into the chunk list or -1
  double overhang_m = 0.0;    // how far any chunk's box reaches beyond its cell
  void note_overhang(const Aabb& box, int cx, int cy) {
    if (box.empty()) return;
    const double cell_lo[2] = {x0_m + cx * cell_m, y0_m + cy * cell_m};
    for (int k = 0; k < 2; ++k) {
      overhang_m = std::max(overhang_m, cell_lo[k] - box.lo[k]);
      overhang_m = std::max(overhang_m, box.hi[k] - (cell_lo[k] + cell_m));
    }
  }
};

// The cells [i0, i1] x [j0, j1] of `grid` that the world box (lo, hi) touches.
struct CellRange {
  int i0 = 0, i1 = -1, j0 = 0, j1 = -1;
};
CellRange cells_touching(const ChunkGrid& grid, const double lo[2], const double hi[2]) {
  CellRange r;
  const double pad = grid.overhang_m + 1e-6;
  r.i0 = std::max(0, static_cast<int>(std::floor((lo[0] - pad - grid.x0_m) / grid.cell_m)));
  r.i1 =
      std::min(grid.nx - 1, static_cast<int>(std::floor((hi[0] + pad - grid.x0_m) / grid.cell_m)));
  r.j0 = std::max(0, static_cast<int>(std::floor((lo[1] - pad - grid.y0_m) / grid.cell_m)));
  r.j1 =
      std::min(grid.ny - 1, static_cast<int>(std::floor((hi[1] + pad - grid.y0_m) / grid.cell_m)));
  return r;
}

using Mat4 = std::array<double, 16>;  // row-major

Mat4 multiply(const Mat4& a, const Mat4& b) {
  Mat4 c{};
  for (int r = 0; r < 4; ++r)
    for (int k = 0; k < 4; ++k)
      for (int col = 0; col < 4; ++col) c[r * 4 + col] += a[r * 4 + k] * b[k * 4 + col];
  return c;
}

// Frustum test of a box given relative to the origin used by the clip matrix.
bool box_visible(const Mat4& M, const Aabb& b, const double origin[3]) {
  for (int plane = 0; plane < 6; ++plane) {
    const int row = plane / 2;
    const double sign = plane % 2 == 0 ? 1.0 : -1.0;
    double n[4];
    for (int k = 0; k < 4; ++k) n[k] = M[12 + k] + sign * M[row * 4 + k];
    double d = n[3];
    for (int k = 0; k < 3; ++k) d += n[k] * ((n[k] >= 0 ? b.hi[k] : b.lo[k]) - origin[k]);
    if (d < 0.0) return false;
  }
  return true;
}

GLuint compile(GLenum type, const std::string& defines, const char* source) {
  const std::string text = "#version 330 core\n" + defines + source;
  const char* c_text = text.c_str();
  const GLuint shader = glCreateShader(type);
  glShaderSource(shader, 1, &c_text, nullptr);
  glCompileShader(shader);
  GLint ok = 0;
  glGetShaderiv(shader, GL_COMPILE_STATUS, &ok);
  if (!ok) {
    char log[2048];
    glGetShaderInfoLog(shader, sizeof log, nullptr, log);
    throw std::runtime_error(std::string("sim renderer: shader compile failed: ") + log);
  }
  return shader;
}

GLuint link(const std::string& defines, const char* vertex_source, const char* fragment_source) {
  const GLuint vs = compile(GL_VERTEX_SHADER, defines, vertex_source);
  const GLuint fs = compile(GL_FRAGMENT_SHADER, defines, fragment_source);
  const GLuint program = glCreateProgram();
  glAttachShader(program, vs);
  glAttachShader(program, fs);
  glLinkProgram(program);
  glDeleteShader(vs);
  glDeleteShader(fs);
  GLint linked = 0;
  glGetProgramiv(program, GL_LINK_STATUS, &linked);
  if (!linked) throw std::runtime_error("sim renderer: shader program failed to link");
  return program;
}

// A lit program (soil or plants) and where its uniforms are.
struct LitProgram {
  GLuint id = 0;
  GLint clip = -1, origin = -1, sun = -1, ambient_rgb = -1, direct_rgb = -1, overcast = -1;
  GLint shadow_from_local = -1, shadow_map = -1, shadow_texel = -1;
  GLint uv_offset = -1, uv_per_m = -1, texture = -1, detail = -1;
  void create(const std::string& defines) {
    id = link(defines, kVertexShader, kFragmentShader);
    clip = glGetUniformLocation(id, "u_clip_from_local");
    origin = glGetUniformLocation(id, "u_origin");
    sun = glGetUniformLocation(id, "u_sun");
    ambient_rgb = glGetUniformLocation(id, "u_ambient_rgb");
    direct_rgb = glGetUniformLocation(id, "u_direct_rgb");
    overcast = glGetUniformLocation(id, "u_overcast");
    shadow_from_local = glGetUniformLocation(id, "u_shadow_from_local");
    shadow_map = glGetUniformLocation(id, "u_shadow_map");
    shadow_texel = glGetUniformLocation(id, "u_shadow_texel");
    uv_offset = glGetUniformLocation(id, "u_uv_offset");
    uv_per_m = glGetUniformLocation(id, "u_uv_per_m");
    texture = glGetUniformLocation(id, "u_texture");
    detail = glGetUniformLocation(id, "u_detail");
  }
};

void set_vertex_layout() {
  glEnableVertexAttribArray(0);
  glEnableVertexAttribArray(1);
  glEnableVertexAttribArray(2);
  glVertexAttribPointer(0, 3, GL_FLOAT, GL_FALSE, sizeof(Vertex),
                        reinterpret_cast<void*>(offsetof(Vertex, pos)));
  glVertexAttribPointer(1, 3, GL_FLOAT, GL_FALSE, sizeof(Vertex),
                        reinterpret_cast<void*>(offsetof(Vertex, normal)));
  glVertexAttribPointer(2, 3, GL_FLOAT, GL_FALSE, sizeof(Vertex),
                        reinterpret_cast<void*>(offsetof(Vertex, color)));
}

void to_column_major(const Mat4& M, float m[16]) {
  for (int r = 0; r < 4; ++r)
    for (int c = 0; c < 4; ++c) m[c * 4 + r] = static_cast<float>(M[r * 4 + c]);
}

// The 12 triangles of a box with half sides (hx, hy, hz) centred at (cx, cy, cz) in the frame
// T (row-major 4x4, to world).
void append_box(std::vector<Vertex>& out, const double T[16], double cx, double cy, double cz,
                double hx, double hy, double hz, const float color[3]) {
  double corners[8][3];
  for (int c = 0; c < 8; ++c) {
    const double local[3] = {cx + ((c & 1) ? hx : -hx), cy + ((c & 2) ? hy : -hy),
                             cz + ((c & 4) ? hz : -hz)};
    for (int r = 0; r < 3; ++r) {
      corners[c][r] = T[r * 4 + 3];
      for (int j = 0; j < 3; ++j) corners[c][r] += T[r * 4 + j] * local[j];
    }
  }
  static const int faces[6][4] = {{0, 1, 3, 2}, {4, 5, 7, 6}, {0, 1, 5, 4},
                                  {2, 3, 7, 6}, {0, 2, 6, 4}, {1, 3, 7, 5}};
  for (const auto& f : faces) {
    push_triangle(out, corners[f[0]], corners[f[1]], corners[f[2]], color);
    push_triangle(out, corners[f[0]], corners[f[2]], corners[f[3]], color);
  }
}

double seconds_since(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

// RGBA -> RGB, four pixels per round with plain integer moves (any CPU).
void rgba_to_rgb_portable(const std::uint8_t* src, std::uint8_t* dst, std::size_t n) {
  std::size_t k = 0;
  for (; k + 4 <= n; k += 4, src += 16, dst += 12) {
    std::uint32_t p[4];
    std::memcpy(p, src, 16);
    const std::uint32_t q[3] = {(p[0] & 0xFFFFFFu) | (p[1] << 24),
                                ((p[1] >> 8) & 0xFFFFu) | (p[2] << 16),
                                ((p[2] >> 16) & 0xFFu) | (p[3] << 8)};
    std::memcpy(dst, q, 12);
  }
  for (; k < n; ++k, src += 4, dst += 3) {
    dst[0] = src[0];
    dst[1] = src[1];
    dst[2] = src[2];
  }
}

#if defined(__x86_64__) || defined(__i386__)
// RGBA -> RGB with one byte shuffle per four pixels: the readback's conversion was a tenth of
// a whole run's CPU time with the integer version.
__attribute__((target("ssse3"))) void rgba_to_rgb_ssse3(const std::uint8_t* src, std::uint8_t* dst,
                                                        std::size_t n) {
  const __m128i drop_alpha = _mm_setr_epi8(0, 1, 2, 4, 5, 6, 8, 9, 10, 12, 13, 14, -1, -1, -1, -1);
  std::size_t k = 0;
  // 16 pixels in, 48 bytes out per round; the last round of each store overlaps the next.
  for (; k + 16 <= n; k += 16, src += 64, dst += 48) {
    const __m128i a =
        _mm_shuffle_epi8(_mm_loadu_si128(reinterpret_cast<const __m128i*>(src)), drop_alpha);
    const __m128i b =
        _mm_shuffle_epi8(_mm_loadu_si128(reinterpret_cast<const __m128i*>(src + 16)), drop_alpha);
    const __m128i c =
        _mm_shuffle_epi8(_mm_loadu_si128(reinterpret_cast<const __m128i*>(src + 32)), drop_alpha);
    const __m128i d =
        _mm_shuffle_epi8(_mm_loadu_si128(reinterpret_cast<const __m128i*>(src + 48)), drop_alpha);
    // Pack the four 12-byte groups into three 16-byte words.
    const __m128i o0 = _mm_or_si128(a, _mm_slli_si128(b, 12));
    const __m128i o1 = _mm_or_si128(_mm_srli_si128(b, 4), _mm_slli_si128(c, 8));
    const __m128i o2 = _mm_or_si128(_mm_srli_si128(c, 8), _mm_slli_si128(d, 4));
    _mm_storeu_si128(reinterpret_cast<__m128i*>(dst), o0);
    _mm_storeu_si128(reinterpret_cast<__m128i*>(dst + 16), o1);
    _mm_storeu_si128(reinterpret_cast<__m128i*>(dst + 32), o2);
  }
  rgba_to_rgb_portable(src, dst, n - k);
}
#endif

void rgba_to_rgb(const std::uint8_t* src, std::uint8_t* dst, std::size_t n) {
#if defined(__x86_64__) || defined(__i386__)
  static const bool ssse3 = __builtin_cpu_supports("ssse3");
  if (ssse3) return rgba_to_rgb_ssse3(src, dst, n);
#endif
  rgba_to_rgb_portable(src, dst, n);
}

// Chunks whose geometry is built when they come into view and dropped when they have not been
// drawn for a while (least recently used first), so memory stays bounded however large the
// field: a chunk's vertices are the same whenever they are rebuilt (seeded per plant or cell).
struct LazyChunks {
  static constexpr std::size_t kMaxResident = 128;
  std::vector<Chunk> chunks;
  ChunkGrid grid;
  std::vector<GLuint> vao, vbo;  // 0: not resident
  std::vector<long> used;        // frame it was last drawn
  std::vector<std::size_t> resident;
  std::function<void(std::size_t, std::vector<Vertex>&)> build;

  void finish_setup() {
    vao.assign(chunks.size(), 0);
    vbo.assign(chunks.size(), 0);
    used.assign(chunks.size(), -1);
  }
  void make_resident(std::size_t k, std::vector<Vertex>& scratch) {
    if (vbo[k] != 0) return;
    scratch.clear();
    build(k, scratch);
    glGenVertexArrays(1, &vao[k]);
    glBindVertexArray(vao[k]);
    glGenBuffers(1, &vbo[k]);
    glBindBuffer(GL_ARRAY_BUFFER, vbo[k]);
    glBufferData(GL_ARRAY_BUFFER, static_cast<GLsizeiptr>(scratch.size() * sizeof(Vertex)),
                 scratch.data(), GL_STATIC_DRAW);
    set_vertex_layout();
    resident.push_back(k);
  }
  void release(std::size_t k) {
    glDeleteBuffers(1, &vbo[k]);
    glDeleteVertexArrays(1, &vao[k]);
    vbo[k] = vao[k] = 0;
  }
  // Drops the least recently drawn chunks beyond the limit (never one drawn this frame).
  void evict(long frame) {
    if (resident.size() <= kMaxResident) return;
    std::sort(resident.begin(), resident.end(),
              [&](std::size_t a, std::size_t b) { return used[a] > used[b]; });
    while (resident.size() > kMaxResident && used[resident.back()] < frame) {
      release(resident.back());
      resident.pop_back();
    }
  }
  void release_all() {
    for (std::size_t k : resident) release(k);
    resident.clear();
  }
};

// Calls f(chunk) for the chunks of `grid` in the cells of `region` (all chunks when region is
// null), in the order the chunks were built, so the draw order is the same either way.
template <class F>
void for_chunks(const std::vector<Chunk>& chunks, const ChunkGrid& grid, const double (*region)[2],
                F&& f) {
  if (region == nullptr) {
    for (const Chunk& c : chunks) f(c);
    return;
  }
  const CellRange r = cells_touching(grid, region[0], region[1]);
  for (int j = r.j0; j <= r.j1; ++j) {
    for (int i = r.i0; i <= r.i1; ++i) {
      const int k = grid.chunk_at[static_cast<std::size_t>(j) * grid.nx + i];
      if (k >= 0) f(chunks[static_cast<std::size_t>(k)]);
    }
  }
}

}  // namespace

struct Renderer::Impl {
  const EglContext* context = nullptr;
  RenderOptions options;
  bool shadows = false;  // a sun to cast them and light.shadows
  bool textured = false;
  LitProgram soil_program, plant_program;
  GLuint depth_program = 0;
  GLint depth_clip = -1, depth_origin = -1;
  GLuint terrain_vao = 0, terrain_vbo = 0, terrain_ibo = 0;
  FieldConfig field_config;
  std::vector<Plant> plants;
  std::vector<double> plant_ground_z;
  std::vector<std::vector<std::uint32_t>> plant_chunk_members;  // plant indices per chunk
  LazyChunks plant_set, item_set;                               // plants and weeds; stones, straw
  std::vector<std::pair<int, int>> item_chunk_cell;             // (cx, cy) per item chunk
  std::unique_ptr<Terrain> terrain;                             // for the items' ground heights
  long frame_counter = 0;
  std::vector<Vertex> scratch;
  GLuint robot_vao = 0, robot_vbo = 0;
  std::vector<Chunk> terrain_chunks;
  ChunkGrid terrain_grid;
  Aabb field_box;              // the whole terrain
  double scene_z_hi = -1e300;  // top of everything drawn (terrain, plants, items)
  double robot_z_hi = -1e300;  // top of the robot boxes of this frame
  Aabb overview_box;           // what the top view shows: rows, plants and headland plus 1 m
  GLuint fbo = 0, color_rb = 0, depth_rb = 0;
  int fbo_width = 0, fbo_height = 0;
  GLuint shadow_fbo = 0, shadow_tex = 0, detail_tex = 0;
  int shadow_px = 0;
  float sun[3] = {0, 0, 1};
  float ambient_rgb[3] = {0, 0, 0}, direct_rgb[3] = {0, 0, 0};  // before exposure gain
  float sky_rgb[3] = {0.62f, 0.74f, 0.86f};
  std::vector<std::uint8_t> rgba;  // readback buffer

  void ensure_framebuffer(int w, int h) {
    if (fbo != 0 && w == fbo_width && h == fbo_height) return;
    if (fbo == 0) {
      glGenFramebuffers(1, &fbo);
      glGenRenderbuffers(1, &color_rb);
      glGenRenderbuffers(1, &depth_rb);
    }
    glBindRenderbuffer(GL_RENDERBUFFER, color_rb);
    glRenderbufferStorage(GL_RENDERBUFFER, GL_RGBA8, w, h);
    glBindRenderbuffer(GL_RENDERBUFFER, depth_rb);
    glRenderbufferStorage(GL_RENDERBUFFER, GL_DEPTH_COMPONENT24, w, h);
    glBindFramebuffer(GL_FRAMEBUFFER, fbo);
    glFramebufferRenderbuffer(GL_FRAMEBUFFER, GL_COLOR_ATTACHMENT0, GL_RENDERBUFFER, color_rb);
    glFramebufferRenderbuffer(GL_FRAMEBUFFER, GL_DEPTH_ATTACHMENT, GL_RENDERBUFFER, depth_rb);
    if (glCheckFramebufferStatus(GL_FRAMEBUFFER) != GL_FRAMEBUFFER_COMPLETE) {
      throw std::runtime_error("sim renderer: framebuffer " + std::to_string(w) + "x" +
                               std::to_string(h) + " incomplete");
    }
    fbo_width = w;
    fbo_height = h;
  }

  void ensure_shadow_map(int px) {
    if (shadow_fbo != 0 && px == shadow_px) return;
    if (shadow_fbo == 0) {
      glGenFramebuffers(1, &shadow_fbo);
      glGenTextures(1, &shadow_tex);
    }
    glBindTexture(GL_TEXTURE_2D, shadow_tex);
    glTexImage2D(GL_TEXTURE_2D, 0, GL_DEPTH_COMPONENT24, px, px, 0, GL_DEPTH_COMPONENT,
                 GL_UNSIGNED_INT, nullptr);
    // Hardware comparison with bilinear filtering: each lookup is a 2x2 PCF.
    glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MIN_FILTER, GL_LINEAR);
    glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MAG_FILTER, GL_LINEAR);
    glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_COMPARE_MODE, GL_COMPARE_REF_TO_TEXTURE);
    glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_COMPARE_FUNC, GL_LEQUAL);
    // Outside the map nothing casts a shadow.
    glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_WRAP_S, GL_CLAMP_TO_BORDER);
    glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_WRAP_T, GL_CLAMP_TO_BORDER);
    const float border[4] = {1.0f, 1.0f, 1.0f, 1.0f};
    glTexParameterfv(GL_TEXTURE_2D, GL_TEXTURE_BORDER_COLOR, border);
    glBindFramebuffer(GL_FRAMEBUFFER, shadow_fbo);
    glFramebufferTexture2D(GL_FRAMEBUFFER, GL_DEPTH_ATTACHMENT, GL_TEXTURE_2D, shadow_tex, 0);
    glDrawBuffer(GL_NONE);
    glReadBuffer(GL_NONE);
    if (glCheckFramebufferStatus(GL_FRAMEBUFFER) != GL_FRAMEBUFFER_COMPLETE) {
      throw std::runtime_error("sim renderer: shadow map " + std::to_string(px) + "x" +
                               std::to_string(px) + " incomplete");
    }
    shadow_px = px;
  }

  // The sun's orthographic view of the ground box (lo, hi) (relative to origin) and of
  // whatever stands between it and the sun; draws the casters (plants, weeds, ground items,
  // the robot boxes) into the shadow map. Returns the map's lookup matrix: local position ->
  // (s, t, depth) in [0, 1].
  Mat4 shadow_pass(const double origin[3], const double recv_lo[3], const double recv_hi[3],
                   const double (*region)[2], int px, GLsizei robot_vertices, RenderStats& stats) {
    const double s[3] = {sun[0], sun[1], sun[2]};
    double e1[3] = {1.0, 0.0, 0.0};
    const double sxy = std::hypot(s[0], s[1]);
    if (sxy > 1e-6) {
      e1[0] = -s[1] / sxy;
      e1[1] = s[0] / sxy;
    }
    const double e2[3] = {s[1] * e1[2] - s[2] * e1[1], s[2] * e1[0] - s[0] * e1[2],
                          s[0] * e1[1] - s[1] * e1[0]};
    auto light = [&](const double q[3], double out[3]) {
      out[0] = e1[0] * q[0] + e1[1] * q[1] + e1[2] * q[2];
      out[1] = e2[0] * q[0] + e2[1] * q[1] + e2[2] * q[2];
      out[2] = -(s[0] * q[0] + s[1] * q[1] + s[2] * q[2]);  // grows away from the sun
    };
    // A caster as high as the tallest object shades ground this far away from the sun.
    const double top_rel = std::max(scene_z_hi, robot_z_hi) - origin[2];
    const double reach_m = sxy > 1e-6 ? (top_rel - recv_lo[2]) * sxy / s[2] : 0.0;
    const double shift[2] = {sxy > 1e-6 ? s[0] / sxy * reach_m : 0.0,
                             sxy > 1e-6 ? s[1] / sxy * reach_m : 0.0};
    double lo[3] = {1e300, 1e300, 1e300}, hi[3] = {-1e300, -1e300, -1e300};
    for (int c = 0; c < 16; ++c) {
      const bool caster = c >= 8;
      const double q[3] = {((c & 1) ? recv_hi[0] : recv_lo[0]) + (caster ? shift[0] : 0.0),
                           ((c & 2) ? recv_hi[1] : recv_lo[1]) + (caster ? shift[1] : 0.0),
                           caster ? top_rel : ((c & 4) ? recv_hi[2] : recv_lo[2])};
      double l[3];
      light(q, l);
      for (int k = 0; k < 3; ++k) {
        // The map's extent is the receivers'; its depth range also holds the casters.
        if (k < 2 && caster) continue;
        lo[k] = std::min(lo[k], l[k]);
        hi[k] = std::max(hi[k], l[k]);
      }
    }
    lo[2] -= 0.05;
    hi[2] += 0.05;
    Mat4 M{};
    const double sa = 2.0 / std::max(1e-6, hi[0] - lo[0]), sb = 2.0 / std::max(1e-6, hi[1] - lo[1]);
    const double sc = 2.0 / (hi[2] - lo[2]);
    for (int k = 0; k < 3; ++k) {
      M[0 * 4 + k] = sa * e1[k];
      M[1 * 4 + k] = sb * e2[k];
      M[2 * 4 + k] = -sc * s[k];
    }
    M[3] = -sa * 0.5 * (lo[0] + hi[0]);
    M[7] = -sb * 0.5 * (lo[1] + hi[1]);
    M[11] = -sc * 0.5 * (lo[2] + hi[2]);
    M[15] = 1.0;

    ensure_shadow_map(px);
    glBindFramebuffer(GL_FRAMEBUFFER, shadow_fbo);
    glViewport(0, 0, px, px);
    glEnable(GL_DEPTH_TEST);
    glDepthFunc(GL_LESS);
    glClear(GL_DEPTH_BUFFER_BIT);
    glUseProgram(depth_program);
    float m[16];
    to_column_major(M, m);
    glUniformMatrix4fv(depth_clip, 1, GL_FALSE, m);
    glUniform3f(depth_origin, static_cast<float>(origin[0]), static_cast<float>(origin[1]),
                static_cast<float>(origin[2]));
    // Stored depths pushed away from the sun, so a lit leaf does not shade itself.
    glEnable(GL_POLYGON_OFFSET_FILL);
    glPolygonOffset(1.5f, 4.0f);
    double caster_region[2][2];
    const double(*casters)[2] = nullptr;
    if (region != nullptr) {
      for (int k = 0; k < 2; ++k) {
        caster_region[0][k] = std::min(region[0][k], region[0][k] + shift[k]);
        caster_region[1][k] = std::max(region[1][k], region[1][k] + shift[k]);
      }
      casters = caster_region;
    }
    for (LazyChunks* set : {&plant_set, &item_set}) {
      for_chunks(set->chunks, set->grid, casters, [&](const Chunk& c) {
        if (c.count == 0 || !box_visible(M, c.box, origin)) return;
        const std::size_t k = static_cast<std::size_t>(&c - set->chunks.data());
        set->make_resident(k, scratch);
        set->used[k] = frame_counter;
        glBindVertexArray(set->vao[k]);
        glDrawArrays(GL_TRIANGLES, 0, c.count);
        ++stats.shadow_chunks_drawn;
      });
    }
    if (robot_vertices > 0) {
      glBindVertexArray(robot_vao);
      glDrawArrays(GL_TRIANGLES, 0, robot_vertices);
    }
    glDisable(GL_POLYGON_OFFSET_FILL);
    // [-1, 1] -> [0, 1], and a 2 mm depth bias against acne on curved leaves.
    Mat4 B{};
    B[0] = B[5] = B[10] = 0.5;
    B[3] = B[7] = 0.5;
    B[11] = 0.5 - 0.002 / (hi[2] - lo[2]);
    B[15] = 1.0;
    return multiply(B, M);
  }

  void use_lit(const LitProgram& p, const float clip[16], const double origin[3], double gain,
               const float* shadow_from_local) {
    glUseProgram(p.id);
    glUniformMatrix4fv(p.clip, 1, GL_FALSE, clip);
    glUniform3f(p.origin, static_cast<float>(origin[0]), static_cast<float>(origin[1]),
                static_cast<float>(origin[2]));
    glUniform3fv(p.sun, 1, sun);
    const float g = static_cast<float>(gain);
    glUniform3f(p.ambient_rgb, ambient_rgb[0] * g, ambient_rgb[1] * g, ambient_rgb[2] * g);
    glUniform3f(p.direct_rgb, direct_rgb[0] * g, direct_rgb[1] * g, direct_rgb[2] * g);
    glUniform1i(p.overcast, options.light.sky == Sky::kOvercast ? 1 : 0);
    if (shadow_from_local != nullptr && p.shadow_map >= 0) {
      glUniformMatrix4fv(p.shadow_from_local, 1, GL_FALSE, shadow_from_local);
      glUniform1i(p.shadow_map, 0);
      glUniform1f(p.shadow_texel, 1.0f / static_cast<float>(shadow_px));
    }
    if (p.detail >= 0) {
      const double per_m = 1.0 / options.soil.texture_tile_m;
      // Texture coordinates relative to the origin keep their float precision far out.
      glUniform2f(p.uv_offset,
                  static_cast<float>(origin[0] * per_m - std::floor(origin[0] * per_m)),
                  static_cast<float>(origin[1] * per_m - std::floor(origin[1] * per_m)));
      glUniform1f(p.uv_per_m, static_cast<float>(per_m));
      glUniform1f(p.texture, static_cast<float>(options.soil.texture));
      glUniform1i(p.detail, 1);
    }
  }

  // Draws the visible chunks with clip = M * (p - origin) and reads the image back.
  // region: the world xy box {lo, hi} that holds everything the view can see, or null.
  // recv_lo/hi: the ground box that can be seen (relative to origin), for the shadow map.
  void draw(const Mat4& M, const double origin[3], const double (*region)[2],
            const double recv_lo[3], const double recv_hi[3], int shadow_map_px, double gain, int w,
            int h, Image& out, RenderStats& stats, bool draw_robot, GLsizei robot_vertices) {
    auto t0 = std::chrono::steady_clock::now();
    stats = RenderStats{};
    stats.chunks_total =
        static_cast<int>(terrain_chunks.size() + plant_set.chunks.size() + item_set.chunks.size());
    ++frame_counter;
    float shadow_m[16];
    const float* shadow_from_local = nullptr;
    if (shadows) {
      to_column_major(
          shadow_pass(origin, recv_lo, recv_hi, region, shadow_map_px, robot_vertices, stats),
          shadow_m);
      shadow_from_local = shadow_m;
      glActiveTexture(GL_TEXTURE0);
      glBindTexture(GL_TEXTURE_2D, shadow_tex);
      stats.shadow_s = seconds_since(t0);
    }
    if (textured) {
      glActiveTexture(GL_TEXTURE1);
      glBindTexture(GL_TEXTURE_2D, detail_tex);
      glActiveTexture(GL_TEXTURE0);
    }
    ensure_framebuffer(w, h);
    glBindFramebuffer(GL_FRAMEBUFFER, fbo);
    glViewport(0, 0, w, h);
    glEnable(GL_DEPTH_TEST);
    glDepthFunc(GL_LESS);
    glDisable(GL_CULL_FACE);
    glClearColor(sky_rgb[0], sky_rgb[1], sky_rgb[2], 1.0f);
    glClear(GL_COLOR_BUFFER_BIT | GL_DEPTH_BUFFER_BIT);
    float m[16];
    to_column_major(M, m);

    use_lit(soil_program, m, origin, gain, shadow_from_local);
    // Push the soil back a little so leaves lying on it win the depth test.
    glEnable(GL_POLYGON_OFFSET_FILL);
    glPolygonOffset(1.0f, 2.0f);
    glBindVertexArray(terrain_vao);
    for_chunks(terrain_chunks, terrain_grid, region, [&](const Chunk& c) {
      ++stats.chunks_tested;
      if (!box_visible(M, c.box, origin)) return;
      glDrawElements(GL_TRIANGLES, c.count, GL_UNSIGNED_INT,
                     reinterpret_cast<void*>(static_cast<std::size_t>(c.first) * sizeof(GLuint)));
      ++stats.chunks_drawn;
      stats.triangles_drawn += c.count / 3;
    });
    glDisable(GL_POLYGON_OFFSET_FILL);
    use_lit(plant_program, m, origin, gain, shadow_from_local);
    for (LazyChunks* set : {&plant_set, &item_set}) {
      for_chunks(set->chunks, set->grid, region, [&](const Chunk& c) {
        ++stats.chunks_tested;
        if (c.count == 0 || !box_visible(M, c.box, origin)) return;
        const std::size_t k = static_cast<std::size_t>(&c - set->chunks.data());
        set->make_resident(k, scratch);
        set->used[k] = frame_counter;
        glBindVertexArray(set->vao[k]);
        glDrawArrays(GL_TRIANGLES, 0, c.count);
        ++stats.chunks_drawn;
        stats.triangles_drawn += c.count / 3;
      });
      set->evict(frame_counter);
    }
    if (draw_robot && robot_vertices > 0) {
      glBindVertexArray(robot_vao);
      glDrawArrays(GL_TRIANGLES, 0, robot_vertices);
    }
    glBindVertexArray(0);

    stats.submit_s = seconds_since(t0);
    t0 = std::chrono::steady_clock::now();
    // Waiting here splits the rasteriser's time from the readback's (glReadPixels would wait
    // for it anyway).
    glFinish();
    stats.raster_s = seconds_since(t0);

    t0 = std::chrono::steady_clock::now();
    out.width = w;
    out.height = h;
    out.format = PixelFormat::kRgb8;
    out.pixels.resize(static_cast<std::size_t>(w) * h * 3);
    // Memory row 0 is image row 0 (top): the projection already flips y. RGBA is the
    // renderbuffer's own layout (the fast path in Mesa); alpha is dropped after.
    rgba.resize(static_cast<std::size_t>(w) * h * 4);
    glPixelStorei(GL_PACK_ALIGNMENT, 4);
    glReadPixels(0, 0, w, h, GL_RGBA, GL_UNSIGNED_BYTE, rgba.data());
    stats.readback_s = seconds_since(t0);
    t0 = std::chrono::steady_clock::now();
    rgba_to_rgb(rgba.data(), out.pixels.data(), static_cast<std::size_t>(w) * h);
    stats.convert_s = seconds_since(t0);
  }
};

Renderer::Renderer(const EglContext& context, const Field& field, const Terrain& terrain,
                   const RenderOptions& options)
    : impl_(std::make_unique<Impl>()) {
  Impl& m = *impl_;
  m.context = &context;
  m.options = options;
  context.make_current();
  const LightConfig& light = options.light;
  const double el = light.sun_elevation_deg * M_PI / 180.0;
  const double az = light.sun_azimuth_deg * M_PI / 180.0;
  m.sun[0] = static_cast<float>(std::cos(el) * std::cos(az));
  m.sun[1] = static_cast<float>(std::cos(el) * std::sin(az));
  m.sun[2] = static_cast<float>(std::sin(el));
  // Light colours: the sun (or the overcast sky) at its colour temperature; under a clear sky
  // the rest of the light comes from the blue sky (about 10000 K).
  float tint[3], sky_tint[3];
  light_color(light.color_temperature_k, tint);
  light_color(10000.0, sky_tint);
  const bool overcast = light.sky == Sky::kOvercast;
  for (int k = 0; k < 3; ++k) {
    const double i = light.intensity;
    m.ambient_rgb[k] = static_cast<float>(light.ambient * i * (overcast ? tint[k] : sky_tint[k]));
    m.direct_rgb[k] = static_cast<float>((1.0 - light.ambient) * i * tint[k]);
  }
  if (overcast) {
    m.sky_rgb[0] = 0.78f;
    m.sky_rgb[1] = 0.80f;
    m.sky_rgb[2] = 0.83f;
  }
  m.shadows = light.shadows && !overcast;
  m.textured = options.soil.texture > 0.0;

  const std::string shadow_define = m.shadows ? "#define SHADOWS\n" : "";
  m.soil_program.create("#define SOIL\n" + shadow_define + (m.textured ? "#define TEXTURE\n" : ""));
  m.plant_program.create(shadow_define);
  m.depth_program = link("", kDepthVertexShader, kDepthFragmentShader);
  m.depth_clip = glGetUniformLocation(m.depth_program, "u_clip_from_local");
  m.depth_origin = glGetUniformLocation(m.depth_program, "u_origin");
  if (m.textured) {
    const std::vector<std::uint8_t> texels = clod_texture(options.seed);
    glGenTextures(1, &m.detail_tex);
    glBindTexture(GL_TEXTURE_2D, m.detail_tex);
    glPixelStorei(GL_UNPACK_ALIGNMENT, 1);
    glTexImage2D(GL_TEXTURE_2D, 0, GL_R8, kClodTexturePx, kClodTexturePx, 0, GL_RED,
                 GL_UNSIGNED_BYTE, texels.data());
    glGenerateMipmap(GL_TEXTURE_2D);
    glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MIN_FILTER, GL_LINEAR_MIPMAP_NEAREST);
    glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MAG_FILTER, GL_LINEAR);
    glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_WRAP_S, GL_REPEAT);
    glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_WRAP_T, GL_REPEAT);
  }

  // Terrain: one vertex per grid point, indices grouped by chunk, triangulated like Bullet's
  // heightfield (diagonal from (i+1, j) to (i, j+1)).
  const SoilPainter painter(options.soil, field, terrain, options.seed);
  std::vector<Vertex> vertices(static_cast<std::size_t>(terrain.nx) * terrain.ny);
  for (int j = 0; j < terrain.ny; ++j) {
    for (int i = 0; i < terrain.nx; ++i) {
      Vertex& v = vertices[static_cast<std::size_t>(j) * terrain.nx + i];
      const double x = terrain.x0_m + i * terrain.resolution_m;
      const double y = terrain.y0_m + j * terrain.resolution_m;
      v.pos[0] = static_cast<float>(x);
      v.pos[1] = static_cast<float>(y);
      v.pos[2] = terrain.at(i, j);
      terrain.normal_at(i, j, v.normal);
      float texture_weight = 1.0f;
      painter.paint(x, y, i, j, v.color, texture_weight);
      for (float& n : v.normal) n *= 1.0f + texture_weight;
      m.field_box.add(x, y, terrain.at(i, j));
    }
  }
  const int cells_per_chunk =
      std::max(1, static_cast<int>(std::lround(kChunkM / terrain.resolution_m)));
  std::vector<GLuint> indices;
  m.terrain_grid.x0_m = terrain.x0_m;
  m.terrain_grid.y0_m = terrain.y0_m;
  m.terrain_grid.cell_m = cells_per_chunk * terrain.resolution_m;
  m.terrain_grid.nx = (terrain.nx - 1 + cells_per_chunk - 1) / cells_per_chunk;
  m.terrain_grid.ny = (terrain.ny - 1 + cells_per_chunk - 1) / cells_per_chunk;
  m.terrain_grid.chunk_at.assign(static_cast<std::size_t>(m.terrain_grid.nx) * m.terrain_grid.ny,
                                 -1);
  for (int cj = 0; cj < terrain.ny - 1; cj += cells_per_chunk) {
    for (int ci = 0; ci < terrain.nx - 1; ci += cells_per_chunk) {
      Chunk chunk;
      chunk.first = static_cast<GLint>(indices.size());
      for (int j = cj; j < std::min(cj + cells_per_chunk, terrain.ny - 1); ++j) {
        for (int i = ci; i < std::min(ci + cells_per_chunk, terrain.nx - 1); ++i) {
          const GLuint i00 = static_cast<GLuint>(j * terrain.nx + i), i10 = i00 + 1;
          const GLuint i01 = i00 + static_cast<GLuint>(terrain.nx), i11 = i01 + 1;
          indices.insert(indices.end(), {i00, i01, i10, i10, i01, i11});
          for (GLuint idx : {i00, i10, i01, i11}) {
            chunk.box.add(vertices[idx].pos[0], vertices[idx].pos[1], vertices[idx].pos[2]);
          }
        }
      }
      chunk.count = static_cast<GLsizei>(indices.size()) - chunk.first;
      const int cx = ci / cells_per_chunk, cy = cj / cells_per_chunk;
      m.terrain_grid.chunk_at[static_cast<std::size_t>(cy) * m.terrain_grid.nx + cx] =
          static_cast<int>(m.terrain_chunks.size());
      m.terrain_grid.note_overhang(chunk.box, cx, cy);
      m.terrain_chunks.push_back(chunk);
    }
  }
  glGenVertexArrays(1, &m.terrain_vao);
  glBindVertexArray(m.terrain_vao);
  glGenBuffers(1, &m.terrain_vbo);
  glBindBuffer(GL_ARRAY_BUFFER, m.terrain_vbo);
  glBufferData(GL_ARRAY_BUFFER, static_cast<GLsizeiptr>(vertices.size() * sizeof(Vertex)),
               vertices.data(), GL_STATIC_DRAW);
  glGenBuffers(1, &m.terrain_ibo);
  glBindBuffer(GL_ELEMENT_ARRAY_BUFFER, m.terrain_ibo);
  glBufferData(GL_ELEMENT_ARRAY_BUFFER, static_cast<GLsizeiptr>(indices.size() * sizeof(GLuint)),
               indices.data(), GL_STATIC_DRAW);
  set_vertex_layout();
  glBindVertexArray(0);

  m.scene_z_hi = m.field_box.hi[2];
  const double border_m = field.config.headland_m + 1.0;
  m.overview_box.add(field.min_x_m - border_m, field.min_y_m - border_m, m.field_box.lo[2]);
  m.overview_box.add(field.max_x_m + border_m, field.max_y_m + border_m, m.field_box.hi[2]);

  // Plants and weeds, bucketed by the chunk of their centre.
  const int chunks_x =
      static_cast<int>(std::ceil((terrain.x_max_m() - terrain.x0_m) / kChunkM)) + 1;
  const int chunks_y =
      static_cast<int>(std::ceil((terrain.y_max_m() - terrain.y0_m) / kChunkM)) + 1;
  std::vector<std::vector<std::uint32_t>> buckets(static_cast<std::size_t>(chunks_x) * chunks_y);
  m.field_config = field.config;
  m.plants = field.plants;
  m.plant_ground_z.resize(m.plants.size());
  for (std::size_t i = 0; i < m.plants.size(); ++i) {
    const Plant& p = m.plants[i];
    m.plant_ground_z[i] = terrain.height_at(p.x_m, p.y_m);
    const int cx = std::clamp(static_cast<int>((p.x_m - terrain.x0_m) / kChunkM), 0, chunks_x - 1);
    const int cy = std::clamp(static_cast<int>((p.y_m - terrain.y0_m) / kChunkM), 0, chunks_y - 1);
    buckets[static_cast<std::size_t>(cy) * chunks_x + cx].push_back(static_cast<std::uint32_t>(i));
  }
  for (LazyChunks* set : {&m.plant_set, &m.item_set}) {
    set->grid.x0_m = terrain.x0_m;
    set->grid.y0_m = terrain.y0_m;
    set->grid.cell_m = kChunkM;
    set->grid.nx = chunks_x;
    set->grid.ny = chunks_y;
    set->grid.chunk_at.assign(buckets.size(), -1);
  }
  Impl* self = &m;
  m.plant_set.build = [self](std::size_t k, std::vector<Vertex>& out) {
    Aabb box;
    for (std::uint32_t i : self->plant_chunk_members[k]) {
      append_plant(out, box, self->plants[i], self->plant_ground_z[i], self->field_config);
    }
  };
  for (std::size_t b = 0; b < buckets.size(); ++b) {
    const auto& bucket = buckets[b];
    if (bucket.empty()) continue;
    // Built once here for its box and size only; the vertices are made again when drawn.
    Chunk chunk;
    m.scratch.clear();
    for (std::uint32_t i : bucket) {
      append_plant(m.scratch, chunk.box, m.plants[i], m.plant_ground_z[i], field.config);
    }
    chunk.count = static_cast<GLsizei>(m.scratch.size());
    m.plant_chunk_members.push_back(bucket);
    m.plant_set.grid.chunk_at[b] = static_cast<int>(m.plant_set.chunks.size());
    m.plant_set.grid.note_overhang(chunk.box, static_cast<int>(b % chunks_x),
                                   static_cast<int>(b / chunks_x));
    m.scene_z_hi = std::max(m.scene_z_hi, chunk.box.hi[2]);
    m.plant_set.chunks.push_back(chunk);
  }
  // Stones and straw, per 1 m cell of the same grid.
  const SoilConfig& soil = options.soil;
  if (soil.stone_density_per_m2 > 0.0 || soil.straw_density_per_m2 > 0.0) {
    m.terrain = std::make_unique<Terrain>(terrain);
    m.item_set.build = [self](std::size_t k, std::vector<Vertex>& out) {
      Aabb box;
      const auto [cx, cy] = self->item_chunk_cell[k];
      append_ground_items(out, box, self->options.soil, *self->terrain, self->options.seed,
                          self->item_set.grid.x0_m, self->item_set.grid.y0_m, kChunkM, cx, cy);
    };
    for (int cy = 0; cy < chunks_y; ++cy) {
      for (int cx = 0; cx < chunks_x; ++cx) {
        Chunk chunk;
        m.scratch.clear();
        append_ground_items(m.scratch, chunk.box, soil, terrain, options.seed, terrain.x0_m,
                            terrain.y0_m, kChunkM, cx, cy);
        if (m.scratch.empty()) continue;
        chunk.count = static_cast<GLsizei>(m.scratch.size());
        m.item_set.grid.chunk_at[static_cast<std::size_t>(cy) * chunks_x + cx] =
            static_cast<int>(m.item_set.chunks.size());
        m.item_set.grid.note_overhang(chunk.box, cx, cy);
        m.scene_z_hi = std::max(m.scene_z_hi, chunk.box.hi[2]);
        m.item_set.chunks.push_back(chunk);
        m.item_chunk_cell.emplace_back(cx, cy);
      }
    }
  }
  m.plant_set.finish_setup();
  m.item_set.finish_setup();
  m.scratch.clear();
  m.scratch.shrink_to_fit();
  glGenVertexArrays(1, &m.robot_vao);
  glBindVertexArray(m.robot_vao);
  glGenBuffers(1, &m.robot_vbo);
  glBindBuffer(GL_ARRAY_BUFFER, m.robot_vbo);
  set_vertex_layout();
  glBindVertexArray(0);
  if (glGetError() != GL_NO_ERROR)
    throw std::runtime_error("sim renderer: OpenGL error during setup");
}

Renderer::~Renderer() {
  Impl& m = *impl_;
  try {
    m.context->make_current();
  } catch (...) {
    return;  // context gone: nothing to free
  }
  glDeleteProgram(m.soil_program.id);
  glDeleteProgram(m.plant_program.id);
  glDeleteProgram(m.depth_program);
  m.plant_set.release_all();
  m.item_set.release_all();
  const GLuint buffers[] = {m.terrain_vbo, m.terrain_ibo, m.robot_vbo};
  glDeleteBuffers(3, buffers);
  const GLuint arrays[] = {m.terrain_vao, m.robot_vao};
  glDeleteVertexArrays(2, arrays);
  if (m.fbo != 0) {
    glDeleteFramebuffers(1, &m.fbo);
    const GLuint rbs[] = {m.color_rb, m.depth_rb};
    glDeleteRenderbuffers(2, rbs);
  }
  if (m.shadow_fbo != 0) {
    glDeleteFramebuffers(1, &m.shadow_fbo);
    glDeleteTextures(1, &m.shadow_tex);
  }
  if (m.detail_tex != 0) glDeleteTextures(1, &m.detail_tex);
}

void Renderer::render_camera(const CameraSetup& camera, const double T[16], double gain,
                             Image& out) {
  Impl& m = *impl_;
  m.context->make_current();
  // T_world_camera = T_world_robot * T_robot_camera, from the core's camera model so the
  // rendering and project_robot_point agree by construction.
  const CameraInRobot rc = camera_in_robot(camera.mount);
  double R_wc[9], origin[3];
  for (int r = 0; r < 3; ++r) {
    for (int c = 0; c < 3; ++c) {
      R_wc[r * 3 + c] = 0.0;
      for (int k = 0; k < 3; ++k) R_wc[r * 3 + c] += T[r * 4 + k] * rc.R_robot_camera[k * 3 + c];
    }
    origin[r] = T[r * 4 + 3] + T[r * 4 + 0] * rc.t_robot_camera.x +
                T[r * 4 + 1] * rc.t_robot_camera.y + T[r * 4 + 2] * rc.t_robot_camera.z;
  }
  Mat4 view{};  // p_C = R_wc^T (p_W - origin)
  for (int r = 0; r < 3; ++r)
    for (int c = 0; c < 3; ++c) view[r * 4 + c] = R_wc[c * 3 + r];
  view[15] = 1.0;
  // Pinhole projection from the intrinsics. Pixel centres are at integer (u, v) (OpenCV),
  // GL's at +0.5; y is not negated, so GL's framebuffer row r is image row r (top first).
  const CameraIntrinsics& k = camera.intrinsics;
  const double w = k.width_px, h = k.height_px;
  const double n = m.options.near_clip_m, f = m.options.far_clip_m;
  Mat4 proj{};
  proj[0] = 2.0 * k.fx_px / w;
  proj[2] = 2.0 * (k.cx_px + 0.5) / w - 1.0;
  proj[5] = 2.0 * k.fy_px / h;
  proj[6] = 2.0 * (k.cy_px + 0.5) / h - 1.0;
  proj[10] = (f + n) / (f - n);
  proj[11] = -2.0 * f * n / (f - n);
  proj[14] = 1.0;
  // The part of the view frustum between the lowest ground and the top of the plants: its xy
  // box holds everything the camera can see. Its corners are the frustum's corners inside
  // that slab and the points where the frustum's edges cross the slab's planes.
  double corners[8][3];
  for (int c = 0; c < 8; ++c) {
    const double depth = c < 4 ? n : f;
    const double u = (c & 1) ? w - 0.5 : -0.5, v = (c & 2) ? h - 0.5 : -0.5;
    const double p_c[3] = {(u - k.cx_px) / k.fx_px * depth, (v - k.cy_px) / k.fy_px * depth, depth};
    for (int r = 0; r < 3; ++r) {
      corners[c][r] = origin[r];
      for (int j = 0; j < 3; ++j) corners[c][r] += R_wc[r * 3 + j] * p_c[j];
    }
  }
  static const int edges[12][2] = {{0, 1}, {2, 3}, {0, 2}, {1, 3}, {4, 5}, {6, 7},
                                   {4, 6}, {5, 7}, {0, 4}, {1, 5}, {2, 6}, {3, 7}};
  const double z_lo = m.field_box.lo[2] - 1e-3, z_hi = m.scene_z_hi + 1e-3;
  double region[2][2] = {{1e300, 1e300}, {-1e300, -1e300}};
  auto add = [&](double x, double y) {
    region[0][0] = std::min(region[0][0], x);
    region[0][1] = std::min(region[0][1], y);
    region[1][0] = std::max(region[1][0], x);
    region[1][1] = std::max(region[1][1], y);
  };
  for (const auto& c : corners) {
    if (c[2] >= z_lo && c[2] <= z_hi) add(c[0], c[1]);
  }
  for (const auto& e : edges) {
    const double* a = corners[e[0]];
    const double* b = corners[e[1]];
    for (double z : {z_lo, z_hi}) {
      if ((a[2] - z) * (b[2] - z) >= 0.0) continue;
      const double t = (z - a[2]) / (b[2] - a[2]);
      add(a[0] + t * (b[0] - a[0]), a[1] + t * (b[1] - a[1]));
    }
  }
  // The ground that receives cast shadows: what the camera sees, within kShadowRangeM.
  double recv_lo[3], recv_hi[3];
  for (int r = 0; r < 2; ++r) {
    recv_lo[r] = std::max(region[0][r], origin[r] - kShadowRangeM) - origin[r];
    recv_hi[r] = std::min(region[1][r], origin[r] + kShadowRangeM) - origin[r];
    recv_hi[r] = std::max(recv_hi[r], recv_lo[r]);
  }
  recv_lo[2] = z_lo - origin[2];
  recv_hi[2] = z_hi - origin[2];
  // The cameras do not draw the robot, but its chassis shades the ground they see.
  GLsizei robot_vertices = 0;
  m.robot_z_hi = -1e300;
  const RobotBox& rb = m.options.robot_box;
  if (m.shadows && rb.length_m > 0.0) {
    std::vector<Vertex> verts;
    const float grey[3] = {0.5f, 0.5f, 0.5f};
    append_box(verts, T, 0.0, 0.0, rb.clearance_m + 0.5 * rb.height_m, 0.5 * rb.length_m,
               0.5 * rb.width_m, 0.5 * rb.height_m, grey);
    for (const Vertex& v : verts) m.robot_z_hi = std::max<double>(m.robot_z_hi, v.pos[2]);
    glBindBuffer(GL_ARRAY_BUFFER, m.robot_vbo);
    glBufferData(GL_ARRAY_BUFFER, static_cast<GLsizeiptr>(verts.size() * sizeof(Vertex)),
                 verts.data(), GL_DYNAMIC_DRAW);
    robot_vertices = static_cast<GLsizei>(verts.size());
  }
  m.draw(multiply(proj, view), origin, region, recv_lo, recv_hi, kCameraShadowPx, gain, k.width_px,
         k.height_px, out, stats_, false, robot_vertices);
}

void Renderer::render_topdown(const RobotDescription& robot, const double T[16], int max_side_px,
                              Image& out) {
  Impl& m = *impl_;
  m.context->make_current();
  // The robot as boxes: chassis (Husky yellow) with a dark front half marker and the wheels.
  std::vector<Vertex> verts;
  auto add_box = [&](double cx, double cy, double cz, double hx, double hy, double hz,
                     const float color[3]) { append_box(verts, T, cx, cy, cz, hx, hy, hz, color); };
  const float body[3] = {0.95f, 0.75f, 0.1f}, dark[3] = {0.15f, 0.15f, 0.15f},
              red[3] = {0.85f, 0.1f, 0.1f};
  const double zc = robot.chassis_clearance_m + 0.5 * robot.chassis_height_m;
  add_box(0, 0, zc, 0.5 * robot.chassis_length_m, 0.5 * robot.chassis_width_m,
          0.5 * robot.chassis_height_m, body);
  add_box(0.35 * robot.chassis_length_m, 0, zc + 0.5 * robot.chassis_height_m + 0.01,
          0.1 * robot.chassis_length_m, 0.15 * robot.chassis_width_m, 0.01, red);
  for (double side : {0.5, -0.5}) {
    add_box(0, side * robot.track_m, robot.wheel_radius_m + zc + 0.02, robot.wheel_radius_m,
            0.5 * robot.wheel_width_m, 0.02, dark);
  }
  glBindBuffer(GL_ARRAY_BUFFER, m.robot_vbo);
  glBufferData(GL_ARRAY_BUFFER, static_cast<GLsizeiptr>(verts.size() * sizeof(Vertex)),
               verts.data(), GL_DYNAMIC_DRAW);

  Aabb b = m.overview_box;  // with the robot in view wherever it is
  const double reach_m = 0.6 * std::max(robot.chassis_length_m, robot.chassis_width_m) + 0.5;
  b.add(std::max(m.field_box.lo[0], T[3] - reach_m), std::max(m.field_box.lo[1], T[7] - reach_m),
        b.lo[2]);
  b.add(std::min(m.field_box.hi[0], T[3] + reach_m), std::min(m.field_box.hi[1], T[7] + reach_m),
        b.hi[2]);
  const double span_x = b.hi[0] - b.lo[0], span_y = b.hi[1] - b.lo[1];
  const double px_per_m = max_side_px / std::max(span_x, span_y);
  const int w = std::max(16, static_cast<int>(std::lround(span_x * px_per_m)));
  const int h = std::max(16, static_cast<int>(std::lround(span_y * px_per_m)));
  const double z_lo = b.lo[2] - 1.0, z_hi = b.hi[2] + 3.0;
  Mat4 M{};  // orthographic, image top = north (max y); higher z is nearer
  M[0] = 2.0 / span_x;
  M[3] = -1.0 - 2.0 * b.lo[0] / span_x;
  M[5] = -2.0 / span_y;
  M[7] = 1.0 + 2.0 * b.lo[1] / span_y;
  M[10] = -2.0 / (z_hi - z_lo);
  M[11] = 1.0 + 2.0 * z_lo / (z_hi - z_lo);
  M[15] = 1.0;
  const double origin[3] = {0.0, 0.0, 0.0};
  m.robot_z_hi = -1e300;
  for (const Vertex& v : verts) m.robot_z_hi = std::max<double>(m.robot_z_hi, v.pos[2]);
  const double recv_lo[3] = {b.lo[0], b.lo[1], b.lo[2]}, recv_hi[3] = {b.hi[0], b.hi[1], b.hi[2]};
  m.draw(M, origin, nullptr, recv_lo, recv_hi, kTopdownShadowPx, 1.0, w, h, out, stats_, true,
         static_cast<GLsizei>(verts.size()));
}

}  // namespace cropnav::sim
