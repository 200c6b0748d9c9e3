// The three named gardens: small (~88 m^2), sim18 (18 x 18 m, the ICIAP paper's simulated
// garden, Table 1) and big (~494 m^2, the size of the paper's big real garden).
//
// Every scene has a textured lawn; a boundary of hedge, fence, brick wall and house wall; a
// house with windows and a door; a shed; trees, bushes and flower beds; furniture, a car, a
// bicycle and an umbrella; three AprilTag boards (A3, A2, A1) on distinctive surfaces, each
// with a landmark region next to it on the same surface; and named zones.
#include <random>

#include "tools/simgarden/builder.h"

namespace slowmark::sim {
namespace {
constexpr double kA3W = 0.297, kA3H = 0.420, kA2W = 0.420, kA2H = 0.594, kA1W = 0.594, kA1H = 0.841;

int WindowSurface(SceneBuilder& b) {
  return b.Surf(Material::kWindow, {0.04f, 0.05f, 0.06f}, {0.85f, 0.85f, 0.82f}, 1.0f);
}
int DoorSurface(SceneBuilder& b, Eigen::Vector3f color) {
  return b.Surf(Material::kDoor, color, color * 0.55f, 1.0f);
}

// Furniture group on a patio; in dynamic mode the seed moves it by up to 0.6 m / 40 deg.
void PatioFurniture(SceneBuilder& b, const Vec2& table, bool dynamic, std::mt19937_64& rng) {
  std::uniform_real_distribution<double> off(-0.6, 0.6), turn(-0.7, 0.7);
  const Vec2 shift = dynamic ? Vec2(off(rng), 0.5 * off(rng)) : Vec2::Zero();
  const double yaw = dynamic ? turn(rng) : 0.0;
  b.Table(table + shift, yaw);
  b.Chair(table + shift + Vec2(-1.1, 0), 0.0 + (dynamic ? turn(rng) : 0));
  b.Chair(table + shift + Vec2(1.1, 0), kPi + (dynamic ? turn(rng) : 0));
  b.Umbrella(table + shift + Vec2(dynamic ? off(rng) : 0.0, 0), 1.3);
}

void AddWalkers(Scene* s, SceneBuilder& b, std::mt19937_64& rng, int count) {
  std::uniform_real_distribution<double> ux(s->extent_min.x() + 1, s->extent_max.x() - 1);
  std::uniform_real_distribution<double> uy(s->extent_min.y() + 1, s->extent_max.y() - 1);
  std::uniform_real_distribution<float> uc(0.05f, 0.7f);
  for (int i = 0; i < count; ++i) {
    Walker w;
    for (int k = 0; k < 4; ++k) w.path.push_back(Vec2(ux(rng), uy(rng)));
    w.speed = 0.6 + 0.2 * i;
    w.phase = 17.0 * i;
    w.shirt_surface = b.Surf(Material::kCloth, {uc(rng), uc(rng), uc(rng)}, {0.1f, 0.1f, 0.1f});
    w.trousers_surface = b.Surf(Material::kCloth, {0.1f, 0.12f, uc(rng) * 0.5f}, {0.05f, 0.05f, 0.05f});
    w.skin_surface = b.Surf(Material::kSkin, {0.55f, 0.38f, 0.28f});
    s->walkers.push_back(w);
  }
}

void Sim18(Scene* s, SceneBuilder& b, const SceneOptions& o, std::mt19937_64& rng) {
  s->lawn = {{0, 0}, {18, 0}, {18, 18}, {0, 18}};
  s->extent_min = {-4, -5};
  s->extent_max = {22, 26};
  s->backdrop_center = {9, 9};
  s->backdrop_radius = 45;
  // Four zones, as an owner would name them (issue 27): the quarters of the square lawn.
  s->zones = {{"patio", {{0, 9}, {9, 9}, {9, 18}, {0, 18}}},
              {"flower bed corner", {{9, 9}, {18, 9}, {18, 18}, {9, 18}}},
              {"gate side", {{0, 0}, {9, 0}, {9, 9}, {0, 9}}},
              {"shed corner", {{9, 0}, {18, 0}, {18, 9}, {9, 9}}}};
  // North: the house wall is part of the boundary, fences either side of it.
  const Facade house = b.House({7, 22.2}, {10, 8, 5.5}, 0, Side::kFront);
  const int window = WindowSurface(b);
  for (double x : {0.8, 3.0, 7.6}) b.OnFacade(house, x, 1.0, 1.3, 1.4, window);
  b.OnFacade(house, 3.0, 3.6, 1.3, 1.2, window);
  b.OnFacade(house, 7.6, 3.6, 1.3, 1.2, window);
  b.OnFacade(house, 0.8, 3.6, 1.3, 1.2, window);
  b.OnFacade(house, 5.2, 0.0, 1.0, 2.1, DoorSurface(b, {0.10f, 0.18f, 0.35f}));
  b.Fence({-0.25, 18.25}, {0.5, 18.25}, 1.4);
  b.Fence({12.5, 18.25}, {18.25, 18.25}, 1.4);
  // West fence (faces the garden) with a gate; south brick wall; east hedge.
  const Facade west = b.Fence({-0.25, -0.25}, {-0.25, 18.25}, 1.4);
  b.OnFacade(west, 8.4, 0.05, 1.1, 1.3, DoorSurface(b, {0.35f, 0.28f, 0.12f}));
  b.Wall({18.4, -0.3}, {-0.25, -0.3}, 1.2);
  b.Hedge({18.45, -0.3}, {18.45, 18.3}, 1.9, 0.7);
  // Shed in the south-east corner, facing north into the garden.
  const Vec3 shed_size(3.0, 2.2, 2.2);
  const Facade shed = b.Shed({15.6, 1.5}, shed_size, 0, Side::kBack);
  b.OnFacade(shed, 0.3, 1.0, 0.8, 0.6, window);
  b.OnFacade(shed, 1.9, 0.0, 0.8, 1.85, DoorSurface(b, {0.22f, 0.30f, 0.18f}));
  // Patio with furniture in front of the house.
  b.Patio({4.5, 16.6}, {6.0, 2.6}, 0);
  PatioFurniture(b, {4.5, 16.6}, o.dynamic, rng);
  // Trees, bushes and beds.
  b.Tree({4.0, 6.5}, 5.0, 1.6, 0);
  b.Tree({11.0, 9.5}, 6.0, 2.0, 1);
  b.Tree({14.5, 13.5}, 4.5, 1.4, 2);
  b.Tree({2.0, 12.0}, 3.5, 1.0, 3);
  b.Bush({17.2, 8.0}, 0.7, 0.6, 0.7, 0);
  b.Bush({17.0, 11.0}, 0.6, 0.7, 0.8, 1);
  b.Bush({8.0, 4.0}, 0.5, 0.5, 0.5, 2);
  b.Bush({0.8, 1.0}, 0.6, 0.6, 0.7, 3);
  b.FlowerBed({7.5, 0.8}, {5.0, 1.0}, 0, 0);
  b.FlowerBed({17.3, 4.8}, {1.0, 2.5}, 0, 1);
  b.FlowerBed({10.5, 15.5}, {2.5, 1.2}, 0.3, 2);
  b.Car({6.0, -3.2}, 0.05, {0.45f, 0.04f, 0.03f});
  b.Bicycle({13.3, 1.0}, 0.0);
  b.Ball({9.0, 12.5}, 0.11);
  if (o.anchors) {
    b.TagBoard(shed, 0, 1.15, 0.95, kA3W, kA3H, "shed wall, right of the shed window");
    b.TagBoard(house, 1, 6.35, 0.55, kA1W, kA1H, "house wall, right of the door");
    b.TagBoard(west, 2, 9.65, 0.45, kA2W, kA2H, "west fence, right of the gate");
  }
  b.Landmark(shed, 0, 0, "shed window", 0.3, 1.0, 0.8, 0.6);
  b.Landmark(house, 1, 1, "house door", 5.2, 0.0, 1.0, 2.1);
  b.Landmark(west, 2, 2, "garden gate", 8.4, 0.05, 1.1, 1.3);
  if (o.dynamic) AddWalkers(s, b, rng, 2);
}

void Small(Scene* s, SceneBuilder& b, const SceneOptions& o, std::mt19937_64& rng) {
  // 11 x 8 m = 88 m^2.
  s->lawn = {{0, 0}, {11, 0}, {11, 8}, {0, 8}};
  s->extent_min = {-4, -4};
  s->extent_max = {16, 12};
  s->backdrop_center = {5.5, 4};
  s->backdrop_radius = 40;
  s->zones = {{"patio", {{0, 5}, {4.5, 5}, {4.5, 8}, {0, 8}}},
              {"lawn", {{0, 0}, {11, 0}, {11, 8}, {4.5, 8}, {4.5, 5}, {0, 5}}}};
  const Facade house = b.House({3.5, 12.25}, {9, 8, 5.0}, 0, Side::kFront);
  const int window = WindowSurface(b);
  b.OnFacade(house, 0.7, 1.0, 1.2, 1.3, window);
  b.OnFacade(house, 5.6, 1.0, 1.6, 1.3, window);
  b.OnFacade(house, 0.7, 3.4, 1.2, 1.1, window);
  b.OnFacade(house, 5.6, 3.4, 1.6, 1.1, window);
  b.OnFacade(house, 3.3, 0.0, 1.0, 2.1, DoorSurface(b, {0.45f, 0.08f, 0.06f}));
  b.Fence({8.0, 8.25}, {11.3, 8.25}, 1.5);
  b.Fence({-0.25, -0.25}, {-0.25, 8.25}, 1.5);
  b.Hedge({11.45, -0.3}, {11.45, 8.3}, 1.8, 0.6);
  const Facade south = b.Wall({11.4, -0.3}, {-0.25, -0.3}, 1.3);
  b.OnFacade(south, 5.0, 0.35, 0.7, 0.5, b.Surf(Material::kPaint, {0.1f, 0.3f, 0.15f}));  // letter box
  const Facade shed = b.Shed({9.7, 1.25}, {2.2, 1.8, 2.0}, 0, Side::kLeft);
  b.OnFacade(shed, 0.25, 0.95, 0.6, 0.5, window);
  b.Patio({2.2, 6.7}, {4.2, 2.4}, 0);
  PatioFurniture(b, {2.2, 6.7}, o.dynamic, rng);
  b.Tree({6.5, 4.5}, 4.5, 1.3, 1);
  b.Tree({1.2, 1.2}, 3.2, 0.9, 2);
  b.Bush({10.6, 5.5}, 0.5, 0.5, 0.6, 0);
  b.Bush({7.5, 7.5}, 0.6, 0.4, 0.5, 1);
  b.FlowerBed({4.0, 0.55}, {3.5, 0.8}, 0, 3);
  b.Car({4.0, -3.0}, -0.05, {0.15f, 0.25f, 0.50f});
  b.Bicycle({0.4, 3.8}, kPi / 2);
  if (o.anchors) {
    b.TagBoard(shed, 0, 1.0, 0.9, kA3W, kA3H, "shed wall, right of the shed window");
    b.TagBoard(house, 1, 4.45, 0.6, kA1W, kA1H, "house wall, right of the door");
    b.TagBoard(south, 2, 5.9, 0.3, kA2W, kA2H, "south wall, right of the letter box");
  }
  b.Landmark(shed, 0, 0, "shed window", 0.25, 0.95, 0.6, 0.5);
  b.Landmark(house, 1, 1, "house door", 3.3, 0.0, 1.0, 2.1);
  b.Landmark(south, 2, 2, "letter box", 5.0, 0.35, 0.7, 0.5);
  if (o.dynamic) AddWalkers(s, b, rng, 1);
}

void Big(Scene* s, SceneBuilder& b, const SceneOptions& o, std::mt19937_64& rng) {
  // An L: 26 x 15 m main lawn plus an 8 x 13 m orchard strip = 390 + 104 = 494 m^2.
  s->lawn = {{0, 0}, {26, 0}, {26, 15}, {8, 15}, {8, 28}, {0, 28}};
  s->extent_min = {-5, -5};
  s->extent_max = {31, 32};
  s->backdrop_center = {13, 14};
  s->backdrop_radius = 60;
  // Five zones, as an owner would name them (issue 27): the orchard strip, the lawn west of
  // it, the big tree's lawn, the east lawn by the hedge and the patio strip before the house.
  s->zones = {{"orchard", {{0, 15}, {8, 15}, {8, 28}, {0, 28}}},
              {"back lawn", {{0, 0}, {8, 0}, {8, 15}, {0, 15}}},
              {"big tree", {{8, 0}, {17, 0}, {17, 11}, {8, 11}}},
              {"east lawn", {{17, 0}, {26, 0}, {26, 11}, {17, 11}}},
              {"patio", {{8, 11}, {26, 11}, {26, 15}, {8, 15}}}};
  // House to the north-east of the L, its south-west corner against the lawn.
  const Facade house = b.House({18, 20.3}, {12, 10, 6.0}, 0, Side::kFront);
  const Facade house_west = b.FaceOf({18, 20.3, 0}, {12, 10, 6.0}, 0, Side::kLeft);
  const int window = WindowSurface(b);
  for (double x : {0.8, 3.2, 8.2, 10.3}) b.OnFacade(house, x, 1.0, 1.3, 1.4, window);
  for (double x : {0.8, 3.2, 5.6, 8.2, 10.3}) b.OnFacade(house, x, 3.8, 1.3, 1.3, window);
  b.OnFacade(house, 5.8, 0.0, 1.1, 2.2, DoorSurface(b, {0.15f, 0.15f, 0.15f}));
  b.OnFacade(house_west, 3.0, 1.0, 2.2, 1.5, window);
  b.Fence({8.25, 28.3}, {8.25, 15.3}, 1.5);        // orchard east fence (faces west)
  b.Fence({24.0, 15.3}, {26.3, 15.3}, 1.5);
  const Facade west = b.Fence({-0.3, -0.3}, {-0.3, 28.3}, 1.6);
  b.OnFacade(west, 6.3, 0.05, 1.1, 1.4, DoorSurface(b, {0.30f, 0.24f, 0.10f}));
  b.Hedge({0, 28.45}, {8.3, 28.45}, 2.0, 0.7);
  b.Wall({26.4, -0.35}, {-0.3, -0.35}, 1.2);
  b.Hedge({26.45, -0.35}, {26.45, 15.3}, 2.0, 0.7);
  const Facade shed = b.Shed({2.0, 26.5}, {3.0, 2.2, 2.3}, 0, Side::kFront);
  b.OnFacade(shed, 0.3, 1.0, 0.8, 0.6, window);
  b.OnFacade(shed, 1.9, 0.0, 0.8, 1.9, DoorSurface(b, {0.25f, 0.25f, 0.35f}));
  b.Patio({17.0, 13.6}, {7.0, 2.8}, 0);
  PatioFurniture(b, {16.0, 13.6}, o.dynamic, rng);
  const Vec2 orchard[] = {{2.5, 17.5}, {5.5, 17.8}, {2.7, 21.2}, {5.6, 21.5}, {4.0, 24.0}};
  for (int i = 0; i < 5; ++i) b.Tree(orchard[i], 3.6 + 0.3 * (i % 2), 1.1, uint32_t(i));
  b.Tree({12.0, 6.0}, 6.5, 2.2, 1);
  b.Tree({21.5, 4.5}, 5.0, 1.7, 2);
  b.Tree({3.5, 7.5}, 4.0, 1.3, 0);
  for (int i = 0; i < 6; ++i) b.Bush({25.7, 2.0 + 2.2 * i}, 0.6, 0.6, 0.7, uint32_t(i));
  b.Bush({9.5, 11.0}, 0.8, 0.7, 0.8, 3);
  b.FlowerBed({14.0, 0.7}, {8.0, 1.2}, 0, 0);
  b.FlowerBed({5.5, 11.5}, {2.5, 1.2}, 0.5, 1);
  b.FlowerBed({22.0, 9.0}, {1.5, 3.0}, 0, 2);
  b.Car({10.0, -3.5}, 0.0, {0.75f, 0.75f, 0.78f});
  b.Bicycle({9.0, 14.3}, 0.0);
  if (o.anchors) {
    b.TagBoard(shed, 0, 1.15, 0.95, kA3W, kA3H, "shed wall, right of the shed window");
    b.TagBoard(house, 1, 7.15, 0.55, kA1W, kA1H, "house wall, right of the door");
    b.TagBoard(west, 2, 7.55, 0.45, kA2W, kA2H, "west fence, right of the gate");
  }
  b.Landmark(shed, 0, 0, "shed window", 0.3, 1.0, 0.8, 0.6);
  b.Landmark(house, 1, 1, "house door", 5.8, 0.0, 1.1, 2.2);
  b.Landmark(west, 2, 2, "garden gate", 6.3, 0.05, 1.1, 1.4);
  if (o.dynamic) AddWalkers(s, b, rng, 3);
}
}  // namespace

const std::vector<std::string>& SceneNames() {
  static const std::vector<std::string> names = {"small", "sim18", "big"};
  return names;
}

Scene BuildScene(const SceneOptions& options) {
  options.Check();
  Scene scene;
  scene.name = options.name;
  SceneBuilder b(&scene);
  std::mt19937_64 rng(options.random_seed * 0x9E3779B97F4A7C15ull + 11);
  if (options.name == "sim18") Sim18(&scene, b, options, rng);
  if (options.name == "small") Small(&scene, b, options, rng);
  if (options.name == "big") Big(&scene, b, options, rng);
  return scene;
}

}  // namespace slowmark::sim
