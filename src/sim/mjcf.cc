#include "sim/mjcf.h"

#include <cmath>
#include <numbers>
#include <sstream>

#include "core/error.h"

namespace saki::sim {
namespace {}  // namespace

std::string Vec(const Eigen::Vector3d& v) {
  std::ostringstream s;
  s.precision(9);
  s << v.x() << " " << v.y() << " " << v.z();
  return s.str();
}

std::string PoseAttributes(const core::SE3& X) {
  const Eigen::Quaterniond q = X.rotation().ToQuaternion();
  std::ostringstream s;
  s.precision(12);
  s << "pos=\"" << Vec(X.translation()) << "\" quat=\"" << q.w() << " " << q.x() << " " << q.y()
    << " " << q.z() << "\"";
  return s.str();
}

void WriteObject(std::ostream& out, const TaskObject& o) {
  out << "    <body name=\"" << o.body << "\" " << PoseAttributes(o.pose)
      << (o.mocap ? " mocap=\"true\"" : "") << ">\n";
  if (o.free) out << "      <freejoint name=\"" << o.body << "_free\"/>\n";
  const std::string material = "material=\"" + o.body + "_mat\"";
  const std::string contact =
      " condim=\"6\" friction=\"" + Vec(o.friction) + "\"" +
      (o.contact_priority != 0 ? " priority=\"" + std::to_string(o.contact_priority) + "\"" : "");
  const std::string mass = o.free ? " mass=\"" + std::to_string(o.mass) + "\"" + contact
                                  : " friction=\"0.8 0.01 0.001\"";
  const Eigen::VectorXd& s = o.geometry.size;
  if (o.geometry.shape == scene::Shape::kCylinder && o.ring_inner_radius > 0) {
    // A ring of wall segments: box chords between the inner and outer radius.
    const double r_out = s[0], r_in = o.ring_inner_radius, h = s[1] / 2;
    const int segments = 16;
    const double half_angle = std::numbers::pi / segments;
    const double r_mid = 0.5 * (r_out + r_in) * std::cos(half_angle);
    const double half_len = r_out * std::sin(half_angle) * 1.05;  // slight overlap: no gaps
    const double segment_mass = o.mass / segments;
    for (int k = 0; k < segments; ++k) {
      const double a = 2 * std::numbers::pi * k / segments;
      const Eigen::Quaterniond q(Eigen::AngleAxisd(a, Eigen::Vector3d::UnitZ()));
      out << "      <geom name=\"" << o.body << "_wall" << k << "\" type=\"box\" size=\""
          << 0.5 * (r_out - r_in) << " " << half_len << " " << h << "\" pos=\""
          << Vec(Eigen::Vector3d(r_mid * std::cos(a), r_mid * std::sin(a), 0)) << "\" quat=\""
          << q.w() << " " << q.x() << " " << q.y() << " " << q.z() << "\" " << material
          << " mass=\"" << segment_mass << "\"" << contact << "/>\n";
    }
    if (o.bottom) {
      out << "      <geom name=\"" << o.body << "_bottom\" type=\"cylinder\" size=\"" << r_out
          << " 0.0025\" pos=\"0 0 " << -h + 0.0025 << "\" " << material << " mass=\""
          << segment_mass << "\"" << contact << "/>\n";
    }
  } else if (o.geometry.shape == scene::Shape::kSphere) {
    out << "      <geom name=\"" << o.body << "\" type=\"sphere\" size=\"" << s[0] << "\" "
        << material << mass << "/>\n";
  } else if (o.geometry.shape == scene::Shape::kCylinder) {
    out << "      <geom name=\"" << o.body << "\" type=\"cylinder\" size=\"" << s[0] << " "
        << s[1] / 2 << "\" " << material << mass << "/>\n";
  } else if (o.geometry.shape == scene::Shape::kBox && o.geometry.opening) {
    const double t = 0.01;  // wall thickness
    const Eigen::Vector3d h = s / 2;
    out << "      <geom name=\"" << o.body << "_bottom\" type=\"box\" size=\"" << h.x() << " "
        << h.y() << " " << t / 2 << "\" pos=\"0 0 " << -h.z() + t / 2 << "\" " << material << mass
        << "/>\n";
    const double wall_z = t / 2;  // walls stand on the bottom
    const double wall_h = h.z() - t / 2;
    for (int side = 0; side < 4; ++side) {
      const bool along_x = side < 2;
      const double sign = side % 2 == 0 ? 1.0 : -1.0;
      const Eigen::Vector3d half = along_x ? Eigen::Vector3d(h.x(), t / 2, wall_h)
                                           : Eigen::Vector3d(t / 2, h.y() - t, wall_h);
      const Eigen::Vector3d pos = along_x ? Eigen::Vector3d(0, sign * (h.y() - t / 2), wall_z)
                                          : Eigen::Vector3d(sign * (h.x() - t / 2), 0, wall_z);
      out << "      <geom name=\"" << o.body << "_wall" << side << "\" type=\"box\" size=\""
          << Vec(half) << "\" pos=\"" << Vec(pos) << "\" " << material << mass << "/>\n";
    }
  } else if (o.geometry.shape == scene::Shape::kBox) {
    out << "      <geom name=\"" << o.body << "\" type=\"box\" size=\"" << Vec(s / 2) << "\" "
        << material << mass << "/>\n";
  } else {
    throw Error("task world: object " + o.body + " has an unsupported shape");
  }
  out << "    </body>\n";
}

void WriteObjectMaterial(std::ostream& out, const TaskObject& o) {
  const Eigen::Vector3d dark = 0.6 * o.rgb;
  if (o.speckled) {
    // A cube texture (each face textured on its own: a 2-D texture streaks along box sides and
    // cylinder walls, which defeats stereo matching) with random speckles.
    out << "    <texture name=\"" << o.body << "_tex\" type=\"cube\" builtin=\"checker\" rgb1=\""
        << Vec(o.rgb) << "\" rgb2=\"" << Vec(dark) << "\" width=\"128\" height=\"128\" "
        << "mark=\"random\" random=\"0.2\" markrgb=\"" << Vec(0.35 * o.rgb) << "\"/>\n"
        << "    <material name=\"" << o.body << "_mat\" texture=\"" << o.body << "_tex\"/>\n";
    return;
  }
  out << "    <texture name=\"" << o.body << "_tex\" type=\"2d\" builtin=\"checker\" rgb1=\""
      << Vec(o.rgb) << "\" rgb2=\"" << Vec(dark) << "\" width=\"64\" height=\"64\"/>\n"
      << "    <material name=\"" << o.body << "_mat\" texture=\"" << o.body
      << "_tex\" texrepeat=\"4 4\"/>\n";
}

}  // namespace saki::sim
