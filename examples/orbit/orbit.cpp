// orbit: draws a .lbsp from 24 eye points on a circle around it with lucent_gl, into an OSMesa
// context, and writes frame_00.png .. frame_23.png and sheet.png (the frames at half size, 6 x 4) to
// the current folder. Each frame uploads only the index bytes the order changed.
// usage: orbit FILE.lbsp
#include <GL/osmesa.h>
#include <png.h>

#include <array>
#include <cmath>
#include <cstdio>
#include <stdexcept>
#include <string>
#include <vector>

#include "lucent/gl.hpp"

namespace {

constexpr int kSize = 256, kFrames = 24, kColumns = 6;

// The GL entry points come from OSMesa; lucent_gl asks for each one by name.
void* loader(const char* name) {
  return reinterpret_cast<void*>(OSMesaGetProcAddress(name));
}

// rgba: height rows of width * 4 bytes; bottom_up: row 0 is the bottom (OSMesa's layout).
void write_png(const std::string& path, const std::vector<uint8_t>& rgba, int width, int height,
               bool bottom_up) {
  png_image image{};
  image.version = PNG_IMAGE_VERSION;
  image.width = png_uint_32(width);
  image.height = png_uint_32(height);
  image.format = PNG_FORMAT_RGBA;
  const int stride = (bottom_up ? -1 : 1) * width * 4;
  if (!png_image_write_to_file(&image, path.c_str(), 0, rgba.data(), stride, nullptr))
    throw std::runtime_error(path + ": " + image.message);
}

// Column-major 4x4 products and the camera, in double (positions are relative to the model origin).
using Mat4 = std::array<double, 16>;
Mat4 multiply(const Mat4& a, const Mat4& b) {
  Mat4 out{};
  for (int c = 0; c < 4; ++c)
    for (int r = 0; r < 4; ++r)
      for (int k = 0; k < 4; ++k) out[4 * c + r] += a[4 * k + r] * b[4 * c + k];
  return out;
}

Mat4 look_at(const double eye[3], const double target[3]) {
  double f[3], s[3], u[3];
  for (int k = 0; k < 3; ++k) f[k] = target[k] - eye[k];
  const double fl = std::sqrt(f[0] * f[0] + f[1] * f[1] + f[2] * f[2]);
  for (double& v : f) v /= fl;
  s[0] = -f[2];  // f x up, up = +y
  s[1] = 0;
  s[2] = f[0];
  const double sl = std::sqrt(s[0] * s[0] + s[1] * s[1] + s[2] * s[2]);
  for (double& v : s) v /= sl;
  u[0] = s[1] * f[2] - s[2] * f[1];
  u[1] = s[2] * f[0] - s[0] * f[2];
  u[2] = s[0] * f[1] - s[1] * f[0];
  Mat4 m{};
  for (int k = 0; k < 3; ++k) {
    m[4 * k + 0] = s[k];
    m[4 * k + 1] = u[k];
    m[4 * k + 2] = -f[k];
  }
  m[12] = -(s[0] * eye[0] + s[1] * eye[1] + s[2] * eye[2]);
  m[13] = -(u[0] * eye[0] + u[1] * eye[1] + u[2] * eye[2]);
  m[14] = f[0] * eye[0] + f[1] * eye[1] + f[2] * eye[2];
  m[15] = 1;
  return m;
}

Mat4 perspective(double fov_deg, double near_plane, double far_plane) {
  const double t = 1.0 / std::tan(fov_deg * M_PI / 360.0);
  Mat4 m{};
  m[0] = t;
  m[5] = t;
  m[10] = (far_plane + near_plane) / (near_plane - far_plane);
  m[11] = -1;
  m[14] = 2 * far_plane * near_plane / (near_plane - far_plane);
  return m;
}

}  // namespace

int main(int argc, char** argv) {
  if (argc != 2) {
    std::fprintf(stderr, "usage: %s FILE.lbsp\n", argv[0]);
    return 2;
  }
  try {
    const lucent::BspModel model = lucent::read_lbsp(argv[1]);

    // A 3.3 core context rendering straight into `pixels` (with a depth buffer), no window.
    // clang-format off
    const int attribs[] = {OSMESA_FORMAT, OSMESA_RGBA, OSMESA_DEPTH_BITS, 24, OSMESA_PROFILE, OSMESA_CORE_PROFILE,
                           OSMESA_CONTEXT_MAJOR_VERSION, 3, OSMESA_CONTEXT_MINOR_VERSION, 3, 0};
    // clang-format on
    OSMesaContext context = OSMesaCreateContextAttribs(attribs, nullptr);
    std::vector<uint8_t> pixels(std::size_t(kSize) * kSize * 4);
    if (!context || !OSMesaMakeCurrent(context, pixels.data(), GL_UNSIGNED_BYTE, kSize, kSize))
      throw std::runtime_error("OSMesa: no OpenGL 3.3 core context");
    auto clear_color = reinterpret_cast<void (*)(float, float, float, float)>(loader("glClearColor"));
    auto clear = reinterpret_cast<void (*)(unsigned)>(loader("glClear"));
    auto finish = reinterpret_cast<void (*)()>(loader("glFinish"));

    std::vector<uint8_t> sheet(std::size_t(kColumns * kSize / 2) * (kFrames / kColumns) * (kSize / 2) * 4);
    const int sheet_width = kColumns * kSize / 2;
    std::size_t bytes = 0;
    {
      lucent::GlModel gpu(model, loader);  // once: program, vertex data, opaque indices
      double center[3], radius = 0;
      for (int k = 0; k < 3; ++k) {
        center[k] = 0.5 * (model.bounds_min[k] + model.bounds_max[k]) - model.origin[k];
        const double h = 0.5 * (model.bounds_max[k] - model.bounds_min[k]);
        radius += h * h;
      }
      radius = std::sqrt(radius);
      const double distance = 3.0 * radius;
      const Mat4 projection =
          perspective(45.0, 0.5 * (distance - radius) + 1e-6 * distance, 2 * distance + radius);
      for (int frame = 0; frame < kFrames; ++frame) {
        const double angle = 2 * M_PI * frame / kFrames, elevation = 0.4;
        const double eye[3] = {center[0] + distance * std::cos(elevation) * std::sin(angle),
                               center[1] + distance * std::sin(elevation),
                               center[2] + distance * std::cos(elevation) * std::cos(angle)};
        lucent::View view;
        for (int k = 0; k < 3; ++k) view.eye[k] = eye[k] + model.origin[k];
        gpu.update(view);  // every frame: uploads only the changed index bytes
        bytes += gpu.last_uploaded_bytes();
        const Mat4 mvp = multiply(projection, look_at(eye, center));
        float mvp_f[16];
        for (int k = 0; k < 16; ++k) mvp_f[k] = float(mvp[k]);
        clear_color(0.1f, 0.1f, 0.12f, 1.0f);
        clear(0x4100);  // GL_COLOR_BUFFER_BIT | GL_DEPTH_BUFFER_BIT
        gpu.draw(mvp_f);
        finish();
        char name[32];
        std::snprintf(name, sizeof name, "frame_%02d.png", frame);
        write_png(name, pixels, kSize, kSize, true);
        // The sheet's cell: every second pixel of every second row, top row first.
        const int x0 = (frame % kColumns) * kSize / 2, y0 = (frame / kColumns) * kSize / 2;
        for (int y = 0; y < kSize / 2; ++y)
          for (int x = 0; x < kSize / 2; ++x)
            for (int c = 0; c < 4; ++c)
              sheet[(std::size_t(y0 + y) * sheet_width + x0 + x) * 4 + c] =
                  pixels[(std::size_t(kSize - 1 - 2 * y) * kSize + 2 * x) * 4 + c];
        std::printf("frame %2d: %zu index bytes uploaded\n", frame, gpu.last_uploaded_bytes());
      }
    }  // the GL objects are deleted while the context is current
    write_png("sheet.png", sheet, sheet_width, (kFrames / kColumns) * kSize / 2, false);
    OSMesaDestroyContext(context);
    std::printf("%d frames and sheet.png; %zu index bytes uploaded in all (a full upload: %zu)\n", kFrames,
                bytes, 3 * sizeof(uint32_t) * model.translucent_triangles);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "orbit: %s\n", e.what());
    return 1;
  }
  return 0;
}
