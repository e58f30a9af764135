#include "render/camera.hpp"

#include <algorithm>
#include <cmath>

namespace surfdiff::render {

namespace {
constexpr float kPi = 3.14159265358979f;

// Rotation of v about the unit axis a by angle (Rodrigues).
Vec3 rotate(const Vec3& v, const Vec3& a, float angle) {
  const float c = std::cos(angle), s = std::sin(angle);
  return v * c + cross(a, v) * s + a * (dot(a, v) * (1 - c));
}
}  // namespace

std::array<float, 4> Mat4::apply(const Vec3& p) const {
  std::array<float, 4> out{};
  for (int r = 0; r < 4; ++r) out[std::size_t(r)] = (*this)(r, 0) * p.x + (*this)(r, 1) * p.y + (*this)(r, 2) * p.z + (*this)(r, 3);
  return out;
}

Mat4 operator*(const Mat4& a, const Mat4& b) {
  Mat4 out;
  for (int r = 0; r < 4; ++r)
    for (int c = 0; c < 4; ++c) {
      float s = 0;
      for (int k = 0; k < 4; ++k) s += a(r, k) * b(k, c);
      out(r, c) = s;
    }
  return out;
}

Vec3 Camera::eye() const {
  const Vec3 right = normalized(cross(up, direction));
  return centre + direction * distance + right * pan_x + up * pan_y;
}

Mat4 Camera::view() const {
  // Eye basis: x = right, y = up, z = direction (the eye looks along −z).
  const Vec3 z = normalized(direction), x = normalized(cross(up, z)), y = cross(z, x);
  const Vec3 e = eye();
  Mat4 v;
  for (int c = 0; c < 3; ++c) {
    v(0, c) = x[c];
    v(1, c) = y[c];
    v(2, c) = z[c];
  }
  v(0, 3) = -dot(x, e);
  v(1, 3) = -dot(y, e);
  v(2, 3) = -dot(z, e);
  return v;
}

Mat4 Camera::projection(float aspect) const {
  const float f = 1.0f / std::tan(fov_y_degrees * kPi / 360.0f);
  const float near_plane = std::max(0.05f * radius, distance - 1.5f * radius);
  const float far_plane = distance + 1.5f * radius;
  Mat4 p;
  p.m.fill(0);
  p(0, 0) = f / aspect;
  p(1, 1) = f;
  p(2, 2) = (far_plane + near_plane) / (near_plane - far_plane);
  p(2, 3) = 2 * far_plane * near_plane / (near_plane - far_plane);
  p(3, 2) = -1;
  return p;
}

std::array<float, 3> Camera::project(const Vec3& p, int width, int height) const {
  const auto v = view().apply(p);
  const auto c = (projection(float(width) / float(height)) * view()).apply(p);
  const float w = c[3] != 0 ? c[3] : 1e-20f;
  return {(c[0] / w * 0.5f + 0.5f) * float(width), (0.5f - c[1] / w * 0.5f) * float(height), -v[2]};
}

void Camera::orbit(float yaw, float pitch) {
  direction = normalized(rotate(direction, up, yaw));
  const Vec3 right = normalized(cross(up, direction));
  direction = normalized(rotate(direction, right, pitch));
  up = normalized(cross(direction, right));
}

void Camera::zoom(float factor) { distance = std::clamp(distance * factor, 0.2f * radius, 50.0f * radius); }

void Camera::pan(float dx, float dy) {
  pan_x += dx;
  pan_y += dy;
}

Camera fit_camera(const Vec3& centre, float radius, const Vec3& direction, float aspect,
                  const CameraOptions& options) {
  Camera c;
  c.centre = centre;
  c.radius = std::max(radius, 1e-3f);
  c.fov_y_degrees = options.fov_y_degrees;
  c.direction = norm(direction) > 0 ? normalized(direction) : Vec3{0, 0, 1};
  const Vec3 world_up = std::fabs(c.direction.y) > 0.99f ? Vec3{0, 0, 1} : Vec3{0, 1, 0};
  c.up = normalized(world_up - c.direction * dot(world_up, c.direction));
  // Distance at which the sphere's tangent cone fits the narrower of the two half-angles.
  const float half_y = options.fov_y_degrees * kPi / 360.0f;
  const float half_x = std::atan(std::tan(half_y) * aspect);
  const float half = std::min(half_x, half_y);
  c.distance = c.radius * options.margin / std::sin(half);
  return c;
}

}  // namespace surfdiff::render
