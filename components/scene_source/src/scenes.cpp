// The built-in synthetic scenes. Sizes are those of ordinary furniture and of the objects in
// the papers' experiments (handrail and rung radii 1.6-2.5 cm, valve wheel radius 18 cm).
//
// Expected affordances are those Table II of the hierarchy paper defines for ARMAR-III's hand
// (Table I: 17 cm long, 10 cm broad, 13 cm span) on one primitive of the object: a platform grasp
// needs a face at least 10 x 17 cm, a prismatic grasp an extent under 13 cm across and 10 cm
// along (the rim of a slab, a rod, a small box's face), bimanual ones both hands on one face or
// rim 17-40 cm apart. Grasping a box with two hands on two faces is outside Table II's form.
#include <algorithm>
#include <cmath>

#include "afford/common/error.hpp"
#include "afford/scene_source/synthetic.hpp"

namespace afford::scene_source {
namespace {

using Eigen::Vector3d;
using geometry::Pose3;

Pose3 at(const Vector3d& p) { return Pose3(Eigen::Quaterniond::Identity(), p); }
Pose3 rotated_z(double angle, const Vector3d& p) {
  return Pose3(Eigen::Quaterniond(Eigen::AngleAxisd(angle, Vector3d::UnitZ())), p);
}
// A frame at `centre` whose z axis is `axis`.
Pose3 along(const Vector3d& axis, const Vector3d& centre) {
  return Pose3(geometry::rotation_from_z_and_x_hint(axis, Vector3d::UnitX() + 0.3 * Vector3d::UnitY()),
               centre);
}

Shape box(std::uint32_t object, const Pose3& X_WS, const Vector3d& half, std::uint32_t color) {
  return {Shape::Kind::Box, X_WS, half, object, color};
}
Shape cylinder(std::uint32_t object, const Pose3& X_WS, double radius, double half_length,
               std::uint32_t color) {
  return {Shape::Kind::Cylinder, X_WS, Vector3d(radius, radius, half_length), object, color};
}
// A cylinder between two points.
Shape rod(std::uint32_t object, const Vector3d& a, const Vector3d& b, double radius, std::uint32_t color) {
  return cylinder(object, along(b - a, 0.5 * (a + b)), radius, 0.5 * (b - a).norm(), color);
}
Shape sphere(std::uint32_t object, const Vector3d& centre, double radius, std::uint32_t color) {
  return {Shape::Kind::Sphere, at(centre), Vector3d(radius, 0, 0), object, color};
}

void add_floor(Scene& s, std::uint32_t id) {
  s.objects.push_back({id, "floor", {"Sp", "Bi-Sp"}, {}});
  s.shapes.push_back(box(id, at({1.0, 0.0, -0.01}), {6.0, 6.0, 0.01}, 0x808078));
}

// A 10 cm thick wall standing on the floor, to lean on.
void add_wall(Scene& s, std::uint32_t id, const Vector3d& centre, const Vector3d& half_extents) {
  s.objects.push_back({id, "wall", {"Ln", "Bi-Ln"}, {}});
  s.shapes.push_back(box(id, at(centre), half_extents, 0xE0DCD0));
}

Scene table() {
  Scene s;
  s.name = "table";
  add_floor(s, 1);
  // A 4 cm slab: its rim is held like a rail, by one hand or two.
  s.objects.push_back({2, "table_top", {"Sp", "Bi-Sp", "Ps", "G-Pr", "Hd", "Bi-G-Pr", "Bi-Hd"}, {}});
  s.shapes.push_back(box(2, at({0.0, 0.0, 0.73}), {0.5, 0.4, 0.02}, 0x9C6B3C));
  std::uint32_t id = 3;
  for (double x : {-0.45, 0.45}) {
    for (double y : {-0.35, 0.35}) {
      s.objects.push_back({id, "table_leg", {}, {}});
      s.shapes.push_back(box(id, at({x, y, 0.355}), {0.025, 0.025, 0.355}, 0x6B4A2A));
      ++id;
    }
  }
  // 16 x 10 x 12 cm: every face is smaller than the palm (no G-Pl, so no Ps), and too small for
  // two hands on one face.
  s.objects.push_back({7, "box_small", {"G-Pr", "Lf"}, {}});
  s.shapes.push_back(box(7, rotated_z(0.35, {0.05, -0.15, 0.81}), {0.08, 0.05, 0.06}, 0xC83C32));
  // 12 x 12 x 20 cm: the palm fits its sides; one hand closes across any face.
  s.objects.push_back({8, "box_tall", {"G-Pl", "G-Pr", "Lf", "Ps"}, {}});
  s.shapes.push_back(box(8, rotated_z(-0.2, {0.2, 0.2, 0.85}), {0.06, 0.06, 0.1}, 0x3278C8));
  s.objects.push_back({9, "can_small", {"G-Pr", "G", "Lf"}, {}});
  s.shapes.push_back(cylinder(9, at({-0.15, 0.1, 0.81}), 0.033, 0.06, 0x32B450));
  s.objects.push_back({10, "can_large", {"G-Pr", "G", "Lf"}, {}});
  s.shapes.push_back(cylinder(10, at({0.0, 0.25, 0.84}), 0.045, 0.09, 0xDCC83C));
  s.objects.push_back({11, "ball", {"G", "Lf"}, {}});
  s.shapes.push_back(sphere(11, {-0.2, -0.2, 0.81}, 0.06, 0xE07020));
  s.camera_position = {-1.1, 0.0, 1.45};
  s.camera_target = {0.05, 0.0, 0.75};
  return s;
}

// The table's clutter: 18 objects of the table scene's four kinds on the same table, some
// touching (two boxes face to face, two cans, two balls), two stacked on others, so that
// segments meet, occlude and rest on one another as on a real cluttered tabletop.
Scene clutter() {
  Scene s = table();
  s.name = "clutter";
  // Keep the floor, the top and its legs (objects 1-6); replace the objects on it.
  s.objects.erase(
      std::remove_if(s.objects.begin(), s.objects.end(), [](const SceneObject& o) { return o.id > 6; }),
      s.objects.end());
  s.shapes.erase(
      std::remove_if(s.shapes.begin(), s.shapes.end(), [](const Shape& sh) { return sh.object > 6; }),
      s.shapes.end());
  constexpr double kTop = 0.75;  // the top face of the table
  std::uint32_t id = 7;
  const Vector3d small(0.08, 0.05, 0.06), tall(0.06, 0.06, 0.1);
  // Boxes: the table scene's 16 x 10 x 12 cm (no face a palm fits) and 12 x 12 x 20 cm ones.
  const auto add_box = [&](const Vector3d& half, double x, double y, double yaw, double bottom) {
    const bool is_small = half.z() < 0.08;
    s.objects.push_back({id,
                         is_small ? "box_small_" + std::to_string(id) : "box_tall_" + std::to_string(id),
                         is_small ? std::vector<std::string>{"G-Pr", "Lf"}
                                  : std::vector<std::string>{"G-Pl", "G-Pr", "Lf", "Ps"},
                         {}});
    s.shapes.push_back(
        box(id, rotated_z(yaw, {x, y, bottom + half.z()}), half, 0xC83C32 + 0x0A0A00 * (id % 5)));
    return id++;
  };
  const auto add_can = [&](double radius, double half_length, double x, double y) {
    s.objects.push_back({id, "can_" + std::to_string(id), {"G-Pr", "G", "Lf"}, {}});
    s.shapes.push_back(
        cylinder(id, at({x, y, kTop + half_length}), radius, half_length, 0x32B450 + 0x0A000A * (id % 5)));
    return id++;
  };
  const auto add_ball = [&](double x, double y) {
    s.objects.push_back({id, "ball_" + std::to_string(id), {"G", "Lf"}, {}});
    s.shapes.push_back(sphere(id, {x, y, kTop + 0.06}, 0.06, 0xE07020 + 0x000A0A * (id % 5)));
    return id++;
  };
  add_box(small, -0.25, -0.25, 0.0, kTop);  // two boxes face to face (x = -0.17)
  add_box(small, -0.09, -0.25, 0.0, kTop);
  add_box(small, -0.09, -0.25, 0.3, kTop + 0.12);  // ... the second with a box on it
  add_box(tall, 0.25, -0.25, -0.3, kTop);
  add_box(small, 0.25, -0.25, -0.3, kTop + 0.20);  // stacked on the tall one
  add_box(tall, 0.30, 0.10, 0.5, kTop);
  add_box(small, 0.38, -0.05, 0.0, kTop);
  add_box(small, -0.10, 0.28, 1.2, kTop);
  add_box(tall, -0.42, -0.05, 0.2, kTop);
  add_can(0.033, 0.06, -0.30, 0.05);  // two cans side by side
  add_can(0.045, 0.09, -0.222, 0.05);
  add_can(0.045, 0.09, 0.05, 0.25);
  add_can(0.033, 0.06, 0.0, 0.15);
  add_can(0.033, 0.06, -0.05, -0.12);
  add_can(0.045, 0.09, -0.42, 0.20);
  add_ball(0.0, 0.0);  // two balls touching
  add_ball(0.12, 0.0);
  add_ball(-0.35, 0.30);
  return s;
}

Scene staircase() {
  Scene s;
  s.name = "staircase";
  add_floor(s, 1);
  const double x0 = 1.0, rise = 0.17, run = 0.28;
  const int steps = 4;
  for (int i = 0; i < steps; ++i) {
    const std::uint32_t id = 2 + i;
    // A tread supports hands and feet; its nosing is a free edge one grips like a rail: held
    // (Hd: a prismatic grasp on an edge that runs on for the whole 1 m width, Table II) by one
    // hand or by two side by side (Bi-Hd).
    s.objects.push_back(
        {id, "step_" + std::to_string(i + 1), {"Sp", "Bi-Sp", "G-Pr", "Hd", "Bi-G-Pr", "Bi-Hd"}, {}});
    // The top step is a landing, 0.6 m deep.
    const double depth = i + 1 == steps ? 0.6 : run;
    const double height = (i + 1) * rise;
    s.shapes.push_back(box(id, at({x0 + i * run + 0.5 * depth, 0.0, 0.5 * height}),
                           {0.5 * depth, 0.5, 0.5 * height}, 0xA0A0A0 - 0x080808 * i));
  }
  const std::uint32_t rail = 2 + steps;
  s.objects.push_back({rail, "handrail", {"G-Pr", "Hd", "Bi-G-Pr", "Bi-Hd"}, {}});
  const double y = 0.56, height = 0.9;
  const Vector3d start(x0 - 0.1, y, height), end(x0 + steps * run, y, height + steps * rise);
  s.shapes.push_back(rod(rail, start, end + (end - start).normalized() * 0.1, 0.025, 0xC0C0C8));
  const std::uint32_t posts = rail + 1;
  // 0.88 m upright rods: held (Hd) by one hand or grasped by two, one above the other (Bi-G-Pr;
  // not Bi-Hd, whose hands are side by side, eq. 17).
  s.objects.push_back({posts, "handrail_posts", {"G-Pr", "Hd", "Bi-G-Pr"}, {}});
  for (double f : {0.1, 0.9}) {
    const Vector3d top = start + f * (end - start);
    // Beside the steps (|y| > 0.5), so the posts stand on the floor.
    s.shapes.push_back(rod(posts, {top.x(), y, 0.0}, top - Vector3d(0, 0, 0.025), 0.02, 0x909098));
  }
  add_wall(s, posts + 1, {x0 + 1.0, 0.75, 1.25}, {2.0, 0.05, 1.25});
  s.camera_position = {-0.4, -0.5, 1.55};
  s.camera_target = {1.5, 0.15, 0.45};
  return s;
}

Scene ladder() {
  Scene s;
  s.name = "ladder";
  add_floor(s, 1);
  add_wall(s, 2, {1.55, 0.0, 1.5}, {0.05, 2.0, 1.5});
  // A 3 m ladder leaning on the wall at 75 degrees from the floor.
  const double angle = 75.0 * M_PI / 180.0, length = 3.0;
  const Vector3d base(1.5 - length * std::cos(angle), 0.0, 0.0);
  const Vector3d up_ladder(std::cos(angle), 0.0, std::sin(angle));
  // 3 m rails: held by one hand, or by two one above the other (Bi-G-Pr, not Bi-Hd).
  s.objects.push_back({3, "ladder_rails", {"G-Pr", "Hd", "Bi-G-Pr"}, {}});
  for (double y : {-0.22, 0.22}) {
    const Vector3d centre = base + Vector3d(0, y, 0) + 0.5 * length * up_ladder - Vector3d(0.02, 0, 0);
    const Eigen::Matrix3d r = geometry::rotation_from_z_and_x_hint(up_ladder, Vector3d::UnitX());
    s.shapes.push_back(box(3, Pose3(r, centre), {0.015, 0.03, 0.5 * length}, 0xB0B0B8));
  }
  s.objects.push_back({4, "ladder_rungs", {"G-Pr", "Hd", "Bi-G-Pr", "Bi-Hd", "Sp"}, {}});
  for (double d = 0.28; d < length - 0.1; d += 0.28) {
    const Vector3d c = base + d * up_ladder - Vector3d(0.02, 0, 0);
    s.shapes.push_back(rod(4, c - Vector3d(0, 0.22, 0), c + Vector3d(0, 0.22, 0), 0.016, 0xC8C8D0));
  }
  s.camera_position = {-0.9, -0.3, 1.4};
  s.camera_target = {1.2, 0.0, 1.1};
  return s;
}

Scene valve() {
  Scene s;
  s.name = "valve";
  add_floor(s, 1);
  add_wall(s, 2, {1.3, 0.0, 1.25}, {0.05, 1.5, 1.25});
  const Vector3d centre(1.05, 0.0, 1.2);
  const Vector3d axis = -Vector3d::UnitX();  // the wheel faces the camera
  const double major = 0.18, minor = 0.015;
  SceneObject wheel{3, "valve_wheel", {"G-Pr", "Tn", "Bi-G-Pr", "Bi-Tn"}, {}};
  wheel.torus = Torus{centre, axis, major, minor};
  s.objects.push_back(wheel);
  // The rim as 24 short rods joined by spheres: a torus to within 0.2 mm at this size.
  constexpr int segments = 24;
  for (int i = 0; i < segments; ++i) {
    const double a0 = 2.0 * M_PI * i / segments, a1 = 2.0 * M_PI * (i + 1) / segments;
    const Vector3d p0 = centre + major * Vector3d(0, std::cos(a0), std::sin(a0));
    const Vector3d p1 = centre + major * Vector3d(0, std::cos(a1), std::sin(a1));
    s.shapes.push_back(rod(3, p0, p1, minor, 0xC02828));
    s.shapes.push_back(sphere(3, p0, minor, 0xC02828));
  }
  s.objects.push_back({4, "valve_hub", {}, {}});
  s.shapes.push_back(cylinder(4, along(axis, centre), 0.03, 0.02, 0x902020));
  for (int i = 0; i < 3; ++i) {
    const double a = 2.0 * M_PI * i / 3 + 0.5;
    s.shapes.push_back(
        rod(4, centre, centre + major * Vector3d(0, std::cos(a), std::sin(a)), 0.01, 0x902020));
  }
  s.objects.push_back({5, "valve_stem", {}, {}});
  s.shapes.push_back(rod(5, centre + Vector3d(0.01, 0, 0), Vector3d(1.25, 0, 1.2), 0.02, 0x707070));
  // Far and low enough to see the floor in front of the wall as well as the wheel.
  s.camera_position = {-0.8, -0.4, 1.5};
  s.camera_target = {1.05, 0.0, 0.9};
  return s;
}

Scene wall() {
  Scene s;
  s.name = "wall";
  add_floor(s, 1);
  add_wall(s, 2, {1.05, 0.0, 1.25}, {0.05, 1.5, 1.25});
  s.camera_position = {-0.6, -0.5, 1.5};
  s.camera_target = {1.0, 0.2, 1.0};
  return s;
}

}  // namespace

std::vector<std::string> scene_names() {
  return {"table", "staircase", "ladder", "valve", "wall", "clutter"};
}

Scene make_scene(const std::string& name) {
  if (name == "table") return table();
  if (name == "staircase") return staircase();
  if (name == "ladder") return ladder();
  if (name == "valve") return valve();
  if (name == "wall") return wall();
  if (name == "clutter") return clutter();
  std::string known;
  for (const auto& n : scene_names()) known += (known.empty() ? "" : ", ") + n;
  throw InvalidInput("unknown synthetic scene '" + name + "' (known: " + known + ")");
}

}  // namespace afford::scene_source
