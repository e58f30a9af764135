// The orbit camera of a 3D view: matrices and projection of points (Å) to image pixels.
#pragma once

// The view of a 3D scene: an orbit camera around a centre, its matrices, and projection of
// world points (Å) to image pixels (x right, y down, origin at the top-left corner).

#include <array>

#include "nodes/vec3.hpp"  // for Vec3

namespace surfdiff::render {

// A 4×4 float matrix, column-major (OpenGL's layout): m[col * 4 + row].
struct Mat4 {
  std::array<float, 16> m{1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1};
  float operator()(int row, int col) const { return m[std::size_t(col * 4 + row)]; }
  float& operator()(int row, int col) { return m[std::size_t(col * 4 + row)]; }
  // (x, y, z, w) = M (p, 1).
  std::array<float, 4> apply(const Vec3& p) const;
};
Mat4 operator*(const Mat4& a, const Mat4& b);

struct CameraOptions {
  float fov_y_degrees = 30;  // vertical field of view
  float margin = 1.08f;      // the bounding sphere fills 1/margin of the smaller image side
};

struct Camera {
  Vec3 centre;                // the point orbited, Å
  Vec3 direction{0, 0, 1};    // unit vector from the centre to the eye
  Vec3 up{0, 1, 0};           // unit, orthogonal to direction
  float distance = 100;       // eye to centre, Å
  float radius = 30;          // radius of the scene's bounding sphere, Å (sets near/far)
  float fov_y_degrees = 30;
  float pan_x = 0, pan_y = 0;  // shift of the view in the view plane, Å

  Vec3 eye() const;
  Mat4 view() const;
  Mat4 projection(float aspect) const;
  // Pixel coordinates of p in a width × height image and its distance in front of the eye
  // (negative: behind the eye).
  std::array<float, 3> project(const Vec3& p, int width, int height) const;

  // Turns the eye about the up axis by yaw and about the right axis by pitch (radians).
  void orbit(float yaw, float pitch);
  // Moves the eye toward (factor < 1) or away from (factor > 1) the centre.
  void zoom(float factor);
  void pan(float dx, float dy);  // Å in the view plane
};

// A camera looking at a sphere (centre, radius) from `direction` (centre → eye; any length,
// zero gives +z) so that the whole sphere is visible at aspect = width / height. Up is the
// world y axis projected onto the view plane (z when direction is along y).
Camera fit_camera(const Vec3& centre, float radius, const Vec3& direction, float aspect,
                  const CameraOptions& options = {});

}  // namespace surfdiff::render
