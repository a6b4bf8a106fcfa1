#include "sim/gl_screen_texture.h"

#include <GL/gl.h>
#include <GL/glext.h>
#include <dlfcn.h>

#include <algorithm>
#include <cstring>

#include "sim/mujoco_errors.h"

namespace baxter::sim {
namespace {

constexpr int kJoinRows = 16;  // changed rows closer than this go into one rectangle
constexpr int kAlign = 4;      // level 2 is a 4 x 4 block of level 0: rectangles start and end on it
constexpr std::size_t kMaxRects = 16;  // more pending than this: their bounding box

// One texel of the level below from its 2 x 2 block: the two horizontal pairs averaged, rounding up,
// then the two averages -- llvmpipe's bilinear blit at the block's centre (glGenerateMipmap).
inline std::uint8_t halve4(const std::uint8_t* p, const std::uint8_t* q) {
  return static_cast<std::uint8_t>((((p[0] + p[3] + 1) >> 1) + ((q[0] + q[3] + 1) >> 1) + 1) >> 1);
}

// dst's texels in r (dst texels; dst is src halved, row lengths in texels) from src.
void halve(const std::uint8_t* src, int src_w, std::uint8_t* dst, int dst_w, TexelRect r) {
  for (int y = r.y0; y < r.y1; ++y) {
    const std::uint8_t* p = src + (std::size_t(2 * y) * src_w + 2 * r.x0) * 3;
    const std::uint8_t* q = p + std::size_t(src_w) * 3;
    std::uint8_t* d = dst + (std::size_t(y) * dst_w + r.x0) * 3;
    for (int x = r.x0; x < r.x1; ++x, p += 6, q += 6, d += 3) {
      d[0] = halve4(p, q);
      d[1] = halve4(p + 1, q + 1);
      d[2] = halve4(p + 2, q + 2);
    }
  }
}

std::vector<std::uint8_t> halved(const std::uint8_t* src, int w, int h) {
  std::vector<std::uint8_t> out(std::size_t(w / 2) * (h / 2) * 3);
  halve(src, w, out.data(), w / 2, {0, 0, w / 2, h / 2});
  return out;
}

// The first and one past the last byte where rows a and b differ (n bytes); first == n: none.
std::pair<int, int> differing_span(const std::uint8_t* a, const std::uint8_t* b, int n) {
  int first = 0, last = n;
  auto word = [](const std::uint8_t* p) {
    std::uint64_t v;
    std::memcpy(&v, p, sizeof v);
    return v;
  };
  while (first + 8 <= n && word(a + first) == word(b + first)) first += 8;  // 8 bytes at a time, then 1
  while (first < n && a[first] == b[first]) ++first;
  if (first == n) return {n, n};
  while (last - 8 >= first && word(a + last - 8) == word(b + last - 8)) last -= 8;
  while (last > first && a[last - 1] == b[last - 1]) --last;
  return {first, last};
}

TexelRect aligned(TexelRect r, int width, int height) {
  r.x0 -= r.x0 % kAlign;
  r.y0 -= r.y0 % kAlign;
  r.x1 = std::min(width, (r.x1 + kAlign - 1) / kAlign * kAlign);
  r.y1 = std::min(height, (r.y1 + kAlign - 1) / kAlign * kAlign);
  return r;
}

using Proc = void (*)();

Proc lookup(const std::string& backend, const char* name) {
  // The context's own loader, found in the global scope as MuJoCo finds it (offscreen_context.cpp
  // opens its library RTLD_GLOBAL).
  using GetProc = Proc (*)(const char*);
  const char* loader = backend == "egl" ? "eglGetProcAddress" : "OSMesaGetProcAddress";
  auto get = reinterpret_cast<GetProc>(dlsym(RTLD_DEFAULT, loader));
  return get ? get(name) : nullptr;
}

}  // namespace

std::vector<TexelRect> changed_rects(const std::uint8_t* a, const std::uint8_t* b, int width, int height) {
  std::vector<TexelRect> rects;
  const int row = width * 3;
  int gap = kJoinRows;
  for (int y = 0; y < height; ++y) {
    const std::uint8_t* ra = a + std::size_t(y) * row;
    const std::uint8_t* rb = b + std::size_t(y) * row;
    if (std::memcmp(ra, rb, row) == 0) {
      ++gap;
      continue;
    }
    auto [first, last] = differing_span(ra, rb, row);
    int x0 = first / 3, x1 = (last + 2) / 3;
    if (gap < kJoinRows && !rects.empty()) {
      TexelRect& r = rects.back();
      r.x0 = std::min(r.x0, x0);
      r.x1 = std::max(r.x1, x1);
      r.y1 = y + 1;
    } else {
      rects.push_back({x0, y, x1, y + 1});
    }
    gap = 0;
  }
  return rects;
}

struct ScreenTexture::Gl {
  void (*ActiveTexture)(GLenum) = nullptr;
  void (*BindTexture)(GLenum, GLuint) = nullptr;
  void (*GenTextures)(GLsizei, GLuint*) = nullptr;
  void (*DeleteTextures)(GLsizei, const GLuint*) = nullptr;
  void (*TexImage2D)(GLenum, GLint, GLint, GLsizei, GLsizei, GLint, GLenum, GLenum, const void*) = nullptr;
  void (*TexSubImage2D)(GLenum, GLint, GLint, GLint, GLsizei, GLsizei, GLenum, GLenum, const void*) = nullptr;
  void (*GetTexImage)(GLenum, GLint, GLenum, GLenum, void*) = nullptr;
  void (*GetTexLevelParameteriv)(GLenum, GLint, GLenum, GLint*) = nullptr;
  void (*TexParameteri)(GLenum, GLenum, GLint) = nullptr;
  void (*PixelStorei)(GLenum, GLint) = nullptr;
  void (*GenerateMipmap)(GLenum) = nullptr;
  GLenum (*GetError)() = nullptr;
  bool ok = false;

  explicit Gl(const std::string& backend) {
    ok = load(backend, ActiveTexture, "glActiveTexture") & load(backend, BindTexture, "glBindTexture") &
         load(backend, GenTextures, "glGenTextures") & load(backend, DeleteTextures, "glDeleteTextures") &
         load(backend, TexImage2D, "glTexImage2D") & load(backend, TexSubImage2D, "glTexSubImage2D") &
         load(backend, GetTexImage, "glGetTexImage") &
         load(backend, GetTexLevelParameteriv, "glGetTexLevelParameteriv") &
         load(backend, TexParameteri, "glTexParameteri") & load(backend, PixelStorei, "glPixelStorei") &
         load(backend, GenerateMipmap, "glGenerateMipmap") & load(backend, GetError, "glGetError");
  }
  static const Gl& of(const std::string& backend) {
    if (backend == "egl") {
      static const Gl egl("egl");
      return egl;
    }
    static const Gl osmesa("osmesa");
    return osmesa;
  }
  template <class F>
  static bool load(const std::string& backend, F& f, const char* name) {
    f = reinterpret_cast<F>(lookup(backend, name));
    return f != nullptr;
  }

  // Texels [r) of `level` from `src` (rows of row_texels), row 0 first.
  void sub_image(int level, TexelRect r, const std::uint8_t* src, int row_texels) const {
    PixelStorei(GL_UNPACK_ALIGNMENT, 1);
    PixelStorei(GL_UNPACK_ROW_LENGTH, row_texels);
    PixelStorei(GL_UNPACK_SKIP_PIXELS, r.x0);
    PixelStorei(GL_UNPACK_SKIP_ROWS, r.y0);
    TexSubImage2D(GL_TEXTURE_2D, level, r.x0, r.y0, r.x1 - r.x0, r.y1 - r.y0, GL_RGB, GL_UNSIGNED_BYTE, src);
    PixelStorei(GL_UNPACK_ROW_LENGTH, 0);
    PixelStorei(GL_UNPACK_SKIP_PIXELS, 0);
    PixelStorei(GL_UNPACK_SKIP_ROWS, 0);
  }
  // The levels from 3 on, from level 2 (the bound texture).
  void mipmaps_from_level2() const {
    TexParameteri(GL_TEXTURE_2D, GL_TEXTURE_BASE_LEVEL, 2);
    GenerateMipmap(GL_TEXTURE_2D);
    TexParameteri(GL_TEXTURE_2D, GL_TEXTURE_BASE_LEVEL, 0);
  }
  std::vector<std::uint8_t> level(int lev) const {
    GLint w = 0, h = 0;
    GetTexLevelParameteriv(GL_TEXTURE_2D, lev, GL_TEXTURE_WIDTH, &w);
    GetTexLevelParameteriv(GL_TEXTURE_2D, lev, GL_TEXTURE_HEIGHT, &h);
    std::vector<std::uint8_t> out(std::size_t(w) * h * 3);
    PixelStorei(GL_PACK_ALIGNMENT, 1);
    if (!out.empty()) GetTexImage(GL_TEXTURE_2D, lev, GL_RGB, GL_UNSIGNED_BYTE, out.data());
    return out;
  }
  int levels() const {
    int n = 0;
    GLint w = 1;
    for (; n < 32; ++n) {
      GetTexLevelParameteriv(GL_TEXTURE_2D, n, GL_TEXTURE_WIDTH, &w);
      if (w <= 0) break;
    }
    return n;
  }
  void clear_errors() const {
    for (int i = 0; i < 16 && GetError() != GL_NO_ERROR; ++i) {
    }
  }

  // Whether the driver's glGenerateMipmap is what ScreenTexture makes: on a random texture whose
  // levels run into odd sizes, levels 1 and 2 halved on the CPU, the rest generated from level 2.
  bool mipmaps_match() const {
    constexpr int w = 64, h = 116;  // 116 -> 58 -> 29 -> 14: an odd level below level 2, like 1380's
    std::vector<std::uint8_t> pic(std::size_t(w) * h * 3);
    std::uint32_t s = 12345;
    for (auto& v : pic) v = static_cast<std::uint8_t>((s = s * 1664525u + 1013904223u) >> 24);
    GLuint tex = 0;
    GenTextures(1, &tex);
    BindTexture(GL_TEXTURE_2D, tex);
    PixelStorei(GL_UNPACK_ALIGNMENT, 1);
    TexImage2D(GL_TEXTURE_2D, 0, GL_RGB, w, h, 0, GL_RGB, GL_UNSIGNED_BYTE, pic.data());
    GenerateMipmap(GL_TEXTURE_2D);
    const int n = levels();
    std::vector<std::vector<std::uint8_t>> driver;
    for (int i = 0; i < n; ++i) driver.push_back(level(i));
    auto l1 = halved(pic.data(), w, h), l2 = halved(l1.data(), w / 2, h / 2);
    bool same = n > 3 && driver[1] == l1 && driver[2] == l2;
    if (same) {
      // Levels 1 and 2 put back as ScreenTexture puts them, the rest from level 2, then all read again.
      sub_image(1, {0, 0, w / 2, h / 2}, l1.data(), w / 2);
      sub_image(2, {0, 0, w / 4, h / 4}, l2.data(), w / 4);
      mipmaps_from_level2();
      for (int i = 0; i < n && same; ++i) same = level(i) == driver[i];
    }
    DeleteTextures(1, &tex);
    BindTexture(GL_TEXTURE_2D, 0);
    return same && GetError() == GL_NO_ERROR;
  }
};

ScreenTexture::ScreenTexture(const mjModel* m, const mjrContext* con, int texid, const std::string& backend,
                             bool full_only)
    : texid_(texid), name_(con->texture[texid]), width_(m->tex_width[texid]), height_(m->tex_height[texid]) {
  gl_ = &Gl::of(backend);
  const Gl& gl = *gl_;
  if (full_only || !gl.ok || m->tex_type[texid] != mjTEXTURE_2D || width_ % kAlign || height_ % kAlign) return;
  gl.clear_errors();
  if (!gl.mipmaps_match()) return;
  // The screen's own levels 1 and 2 as mjr_makeContext made them, kept to halve rectangles of.
  gl.ActiveTexture(GL_TEXTURE0);
  gl.BindTexture(GL_TEXTURE_2D, name_);
  level1_ = gl.level(1);
  level2_ = gl.level(2);
  const std::uint8_t* level0 = m->tex_rgb + m->tex_adr[texid];
  partial_ = gl.GetError() == GL_NO_ERROR && gl.levels() > 3 && level1_ == halved(level0, width_, height_) &&
             level2_ == halved(level1_.data(), width_ / 2, height_ / 2);
  gl.BindTexture(GL_TEXTURE_2D, 0);
}

void add_changes(std::vector<TexelRect>& pending, const std::vector<TexelRect>& more) {
  pending.insert(pending.end(), more.begin(), more.end());
  if (pending.size() <= kMaxRects) return;
  TexelRect box = pending.front();
  for (const TexelRect& r : pending) {
    box = {std::min(box.x0, r.x0), std::min(box.y0, r.y0), std::max(box.x1, r.x1), std::max(box.y1, r.y1)};
  }
  pending.assign(1, box);
}

void ScreenTexture::upload(const mjModel* m, const mjrContext* con, const std::vector<TexelRect>& rects) {
  if (rects.empty()) return;
  if (!partial_) {
    int tex = texid_;
    call_guarded("mjr_uploadTexture", [m, con, tex] { mjr_uploadTexture(m, con, tex); });
    return;
  }
  const std::uint8_t* level0 = m->tex_rgb + m->tex_adr[texid_];
  gl_->ActiveTexture(GL_TEXTURE0);
  gl_->BindTexture(GL_TEXTURE_2D, name_);
  for (const TexelRect& r : rects) {
    // Level 2's texels each stand for a 4 x 4 block of level 0: the rectangle grows to whole blocks.
    TexelRect r0 = aligned(r, width_, height_);
    TexelRect r1 = {r0.x0 / 2, r0.y0 / 2, r0.x1 / 2, r0.y1 / 2};
    TexelRect r2 = {r0.x0 / 4, r0.y0 / 4, r0.x1 / 4, r0.y1 / 4};
    halve(level0, width_, level1_.data(), width_ / 2, r1);
    halve(level1_.data(), width_ / 2, level2_.data(), width_ / 4, r2);
    gl_->sub_image(0, r0, level0, width_);
    gl_->sub_image(1, r1, level1_.data(), width_ / 2);
    gl_->sub_image(2, r2, level2_.data(), width_ / 4);
  }
  gl_->mipmaps_from_level2();
  gl_->BindTexture(GL_TEXTURE_2D, 0);
}

}  // namespace baxter::sim
