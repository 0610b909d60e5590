/// @file
/// @brief Planning: scenario files and maps, validation messages, SIPP against closed forms and
/// against space-time A* (the oracle on the same lattice), limits and clearance of every plan,
/// no-path reasons, the energy objective and replanning.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <algorithm>
#include <fstream>
#include <functional>
#include <limits>

#include "nav4d/core/error.hpp"
#include "nav4d/planning/planner.hpp"
#include "nav4d/planning/scenario.hpp"
#include "support/temp_dir.hpp"

namespace nav4d::test {
namespace {

namespace fs = std::filesystem;
using namespace nav4d::planning;
using ::testing::HasSubstr;

Scenario open_field(int w, int h, double res = 0.25) {
  Scenario s;
  s.map.width = w;
  s.map.height = h;
  s.map.resolution = res;
  s.map.occupied.assign(static_cast<std::size_t>(w * h), 0);
  s.robot = {0.2, 0.8, 1.0};
  s.safety_m = 0.1;
  s.horizon_s = 120;
  return s;
}

void expect_valid_plan(const Scenario& s, const Plan& p) {
  EXPECT_LE(p.max_speed, s.robot.max_speed + 1e-9);
  EXPECT_LE(p.max_accel, s.robot.max_accel * 1.001);
  EXPECT_GE(p.min_clearance_static_m, s.safety_m);
  if (!s.obstacles.empty()) {
    EXPECT_GE(p.min_clearance_dynamic(), s.safety_m);
  }
  EXPECT_NEAR((p.trajectory.back().p - s.goal).norm(), 0.0, 1e-9);
  EXPECT_LT(p.trajectory.back().v.norm(), 1e-9);
  EXPECT_GT(p.arrival_time, s.start_time);
}

/// The first trajectory sample at or after time t (the last one if none).
TrajectorySample sample_at(const Plan& p, double t) {
  for (const auto& smp : p.trajectory) {
    if (smp.t >= t) return smp;
  }
  return p.trajectory.back();
}

/// The energy measure of a plan on its lattice: path length + idle_weight * travel time.
double lattice_energy(const Scenario& s, const Plan& p) {
  double len = 0;
  for (std::size_t i = 1; i < p.lattice.size(); ++i)
    len += (p.lattice[i].tail<2>() - p.lattice[i - 1].tail<2>()).norm();
  return len + s.idle_weight * (p.lattice_arrival_time - s.start_time);
}

TEST(MovingObstacle, RestsBeforeFirstAndAfterLastWaypoint) {
  MovingObstacle o;
  o.waypoints = {{1.0, 0.0, 0.0}, {3.0, 2.0, 4.0}};
  EXPECT_EQ(o.position(0.0), Eigen::Vector2d(0, 0));
  EXPECT_TRUE(o.position(2.0).isApprox(Eigen::Vector2d(1, 2)));
  EXPECT_EQ(o.position(5.0), Eigen::Vector2d(2, 4));
  EXPECT_TRUE(o.velocity(2.0).isApprox(Eigen::Vector2d(1, 2)));
  EXPECT_EQ(o.velocity(4.0), Eigen::Vector2d::Zero());
}

TEST(Scenario, InlineGridRoundTripsThroughTheFile) {
  const fs::path d = fresh_dir();
  RandomScenarioSettings rs;
  rs.size = 40;
  rs.obstacles = 5;
  Scenario s = random_scenario(rs);
  s.start_velocity = {0.3, -0.2};
  write_scenario(d / "s.json", s);
  const Scenario r = read_scenario(d / "s.json");
  EXPECT_EQ(r.start_velocity, s.start_velocity);
  EXPECT_EQ(r.map.width, 40);
  EXPECT_EQ(r.map.occupied, s.map.occupied);
  ASSERT_EQ(r.obstacles.size(), 5u);
  EXPECT_TRUE(r.obstacles[3].waypoints.back().isApprox(s.obstacles[3].waypoints.back()));
  EXPECT_TRUE(r.goal.isApprox(s.goal));
}

TEST(Scenario, RosMapServerPgmAndYaml) {
  const fs::path d = fresh_dir();
  // 4 x 2 P5 image: top row white white black grey, bottom row black white white white.
  {
    std::ofstream pgm(d / "map.pgm", std::ios::binary);
    pgm << "P5\n# made by a test\n4 2\n255\n";
    const unsigned char px[8] = {254, 254, 0, 205, 0, 254, 254, 254};
    pgm.write(reinterpret_cast<const char*>(px), 8);
  }
  write_text(d / "map.yaml",
             "image: map.pgm\nresolution: 0.5\norigin: [-1.0, 2.0, 0.0]\nnegate: 0\noccupied_thresh: "
             "0.65\nfree_thresh: 0.196\n");
  const GridMap m = read_ros_map(d / "map.yaml");
  EXPECT_EQ(m.width, 4);
  EXPECT_EQ(m.height, 2);
  EXPECT_DOUBLE_EQ(m.resolution, 0.5);
  EXPECT_TRUE(m.center(0, 0).isApprox(Eigen::Vector2d(-0.75, 2.25)));
  // Image row 0 is the top: map row 1.
  EXPECT_FALSE(m.occ(0, 1));
  EXPECT_TRUE(m.occ(2, 1));
  EXPECT_TRUE(m.occ(3, 1));  // grey 205 = unknown: occupied for planning
  EXPECT_TRUE(m.occ(0, 0));
  EXPECT_FALSE(m.occ(1, 0));
  write_text(d / "bad.yaml",
             "image: missing.pgm\nresolution: 0.5\norigin: [0, 0, 0]\noccupied_thresh: 0.65\nfree_thresh: 0.196\n");
  EXPECT_THROW((void)read_ros_map(d / "bad.yaml"), IoError);
  write_text(d / "nores.yaml", "image: map.pgm\norigin: [0, 0, 0]\noccupied_thresh: 0.65\nfree_thresh: 0.196\n");
  try {
    (void)read_ros_map(d / "nores.yaml");
    FAIL();
  } catch (const ParseError& e) {
    EXPECT_THAT(e.what(), HasSubstr("resolution"));
  }
}

TEST(Scenario, BadInputNamesTheField) {
  Scenario s = open_field(20, 20);
  s.start = {1, 1};
  s.goal = {40, 1};
  EXPECT_THAT([&] { s.validate(); },
              ::testing::ThrowsMessage<InvalidArgument>(HasSubstr("'goal' (40, 1) is off the map")));
  s.goal = {4, 4};
  s.map.occupied[static_cast<std::size_t>(16 * 20 + 16)] = 1;
  s.goal = s.map.center(16, 16);
  EXPECT_THAT([&] { s.validate(); }, ::testing::ThrowsMessage<InvalidArgument>(HasSubstr("in collision")));
  s.goal = {2, 4};
  s.obstacles.push_back({"walker", 0.3, {{0.0, 1.1, 1.0}, {5.0, 3.0, 3.0}}});
  EXPECT_THAT([&] { s.validate(); }, ::testing::ThrowsMessage<InvalidArgument>(HasSubstr("covers the start")));
  s.obstacles[0].waypoints = {{2.0, 3.0, 3.0}, {1.0, 4.0, 4.0}};
  EXPECT_THAT([&] { s.validate(); }, ::testing::ThrowsMessage<InvalidArgument>(HasSubstr("not after the previous")));
  s.obstacles[0].waypoints = {{1.0, 3.0, 3.0}};
  s.obstacles[0].radius = -1;
  EXPECT_THAT([&] { s.validate(); }, ::testing::ThrowsMessage<InvalidArgument>(HasSubstr("radius")));
  s.obstacles.clear();
  s.start_velocity = {0.0, 0.9};  // faster than max_speed 0.8
  EXPECT_THAT([&] { s.validate(); }, ::testing::ThrowsMessage<InvalidArgument>(HasSubstr("'start_velocity' (0, 0.9)")));
  s.start_velocity.setZero();
  s.robot.max_speed = 1.0;  // = c
  EXPECT_THROW(s.validate(), SuperluminalError);
  // In the file: points and vectors as [x, y], named when they are not.
  const fs::path d = fresh_dir();
  write_text(d / "v.json", R"({"map": {"resolution": 0.5, "grid": ["....", "...."]}, "start": [0.75, 0.75],
    "goal": [1.75, 0.75], "start_velocity": "fast"})");
  EXPECT_THAT(
      [&] { (void)read_scenario(d / "v.json"); },
      ::testing::ThrowsMessage<ParseError>(HasSubstr("field 'start_velocity': is \"fast\": expected [x, y] in m/s")));
  write_text(d / "g.json", R"({"map": {"resolution": 0.5, "grid": ["....", "...."]}, "start": [0.75, 0.75]})");
  EXPECT_THAT([&] { (void)read_scenario(d / "g.json"); },
              ::testing::ThrowsMessage<ParseError>(HasSubstr("field 'goal': missing")));
}

TEST(Scenario, FieldsAreCheckedByNameTypeAndSpelling) {
  const fs::path d = fresh_dir();
  const std::string map = R"("map": {"resolution": 0.5, "origin": [0, 0], "grid": ["....", "...."]})";
  const auto fails_with = [&](const std::string& body, const std::string& message) {
    write_text(d / "s.json", "{" + map + R"(, "start": [0.75, 0.75], "goal": [1.75, 0.75])" + body + "}");
    EXPECT_THAT([&] { (void)read_scenario(d / "s.json"); },
                ::testing::ThrowsMessage<ParseError>(HasSubstr((d / "s.json").string() + ": " + message)))
        << body;
  };
  fails_with(R"(, "robot": {"radius": "big"})", "field 'robot.radius': is \"big\": expected a number in m");
  fails_with(R"(, "horizon": 30)", "field 'horizon': unknown field (known here: map, robot,");
  fails_with(R"(, "robot": {"max_sped": 0.5})", "field 'robot.max_sped': unknown field");
  fails_with(R"(, "horizon_s": null)", "field 'horizon_s': is null: expected a number in s");
  fails_with(R"(, "objective": "fast")", "field 'objective': is \"fast\": expected \"time\" or \"energy\"");
  fails_with(R"(, "obstacles": {"a": 1})", "field 'obstacles': is {\"a\":1}: expected an array of obstacles");
  fails_with(R"(, "obstacles": [{"waypoints": [[0, 1, 1]]}])", "field 'obstacles[0].radius': missing");
  fails_with(R"(, "obstacles": [{"radius": 0.2, "waypoints": [[0, 1, 1], [1, "x", 1]]}])",
             "field 'obstacles[0].waypoints[1]': is [1,\"x\",1]: expected [t, x, y] in s, m, m");
  fails_with(R"(, "obstacles": [{"radius": 0.2, "waypoints": [[0, 1, 1]], "speed": 2}])",
             "field 'obstacles[0].speed': unknown field");
  write_text(d / "m.json", R"({"map": {"resolution": 0.5, "grid": ["....", "..x."]}, "start": [0.75, 0.75],
    "goal": [1.75, 0.75]})");
  EXPECT_THAT([&] { (void)read_scenario(d / "m.json"); },
              ::testing::ThrowsMessage<ParseError>(HasSubstr("field 'map.grid[1]': cell 2 is 'x'")));
  // A comment is allowed anywhere; ids must differ (they name the obstacles in plan.json).
  write_text(d / "ids.json", "{" + map + R"(, "comment": "two walkers", "start": [0.25, 0.25], "goal": [1.75, 0.75],
    "obstacles": [{"id": "w", "radius": 0.1, "waypoints": [[0, 1.75, 0.25]]},
                  {"id": "w", "radius": 0.1, "waypoints": [[0, 0.25, 0.75]], "comment": "the other"}]})");
  EXPECT_THAT(
      [&] { (void)read_scenario(d / "ids.json"); },
      ::testing::ThrowsMessage<DataError>(HasSubstr("'obstacles[1]': id 'w' is already the id of obstacles[0]")));
}

TEST(Scenario, ObstaclesWithoutAnIdAreNotDuplicates) {
  // A scenario built in code may leave the ids empty (Replanner::update_obstacles from a tracker).
  Scenario s = open_field(20, 20);
  s.start = {1, 1};
  s.goal = {4, 4};
  MovingObstacle a, b;
  a.waypoints = {{0.0, 3.0, 1.0}};
  b.waypoints = {{0.0, 1.0, 3.0}};
  s.obstacles = {a, b};
  EXPECT_NO_THROW(s.validate());
  s.obstacles[0].id = s.obstacles[1].id = "x";
  EXPECT_THROW(s.validate(), InvalidArgument);
}

TEST(Scenario, ObstaclesOfAnotherFileAreReadAndNamedThere) {
  const fs::path d = fresh_dir();
  write_text(d / "seen.json", R"({"comment": "as perception writes it", "c": 1.0, "obstacles": [
    {"id": "seen1", "radius": 0.3, "waypoints": [[0.2, 1, 2], [0.4, 1.1, 2.1]]}, {"radius": 0.2, "waypoints": [[0, 3, 3]]}]})");
  const auto o = read_obstacles(d / "seen.json", 5);
  ASSERT_EQ(o.size(), 2u);
  EXPECT_EQ(o[0].id, "seen1");
  EXPECT_EQ(o[1].id, "obstacle6");  // numbered after the scenario's own five
  EXPECT_TRUE(o[0].position(0.3).isApprox(Eigen::Vector2d(1.05, 2.05)));
  write_text(d / "bad.json", R"({"obstacles": [{"radius": 0.3, "waypoints": [[1, 1, 2], [0.5, 1, 2]]}]})");
  EXPECT_THAT([&] { (void)read_obstacles(d / "bad.json"); },
              ::testing::ThrowsMessage<DataError>(
                  HasSubstr((d / "bad.json").string() + ": field 'obstacles[0].waypoints[1]': t = 0.5 is not after")));
  write_text(d / "none.json", R"({"tracks": []})");
  EXPECT_THAT([&] { (void)read_obstacles(d / "none.json"); },
              ::testing::ThrowsMessage<ParseError>(HasSubstr("field 'obstacles': missing")));
  EXPECT_THROW((void)read_obstacles(d / "absent.json"), IoError);
}

TEST(Sipp, GoalAndStartNearTheMapBorderKeepTheSafetyDistanceFromIt) {
  // The border is a wall for the check and, grown by the same margin, for the lattice: a route
  // along the border row, or the tracker's overshoot at a goal cell's centre, would come too close.
  Scenario s = open_field(32, 32);
  s.map.origin = {-4, -6};
  s.start = {3.5, -5.5};  // 0.5 m from two edges (robot radius + safety distance = 0.3 m)
  s.goal = {-3.5, 1.5};   // on a cell corner, 0.5 m from the other two
  const auto out = plan(s);
  ASSERT_TRUE(out.plan) << out.message;
  EXPECT_EQ(out.plan->attempts, 1);
  expect_valid_plan(s, *out.plan);
  for (const auto& smp : out.plan->trajectory) {
    const Eigen::Vector2d lo = s.map.origin, hi = lo + Eigen::Vector2d(8, 8);
    EXPECT_GE(std::min((smp.p - lo).minCoeff(), (hi - smp.p).minCoeff()), s.robot.radius + s.safety_m - 1e-9);
  }
}

TEST(Sipp, ExpansionsDoNotGrowWithTheTimeStepAsAStarsDo) {
  // SIPP's states are safe intervals, A*'s are time steps: on the documented example (a walker
  // waits in the way, a cart crosses it) 32 times finer steps leave SIPP's expansions as they
  // are and multiply A*'s; both find the same lattice arrival at each step size, and the finer
  // one arrives no later (its diagonal is closer to sqrt 2 straight moves).
  const Scenario sc = read_scenario(fs::path(NAV4D_EXAMPLES_DIR) / "crossing.json");
  std::size_t sipp_exp[2] = {0, 0}, astar_exp[2] = {0, 0};
  double arrival[2] = {0, 0};
  for (int i = 0; i < 2; ++i) {
    PlannerSettings ps;
    ps.steps_per_cell = i == 0 ? 2 : 64;
    const auto s = plan(sc, ps);
    ps.algorithm = Algorithm::kAstar;
    const auto a = plan(sc, ps);
    ASSERT_TRUE(s.plan && a.plan) << s.message << a.message;
    EXPECT_NEAR(s.plan->lattice_arrival_time, a.plan->lattice_arrival_time, 1e-9);
    expect_valid_plan(sc, *s.plan);
    sipp_exp[i] = s.expansions;
    astar_exp[i] = a.expansions;
    arrival[i] = s.plan->lattice_arrival_time;
  }
  EXPECT_LE(sipp_exp[1], sipp_exp[0] * 3 / 2);
  EXPECT_GE(astar_exp[1], astar_exp[0] * 10);
  EXPECT_LE(arrival[1], arrival[0] + 1e-9);
}

TEST(Sipp, OpenFieldStraightLineTakesDistanceOverLatticeSpeed) {
  Scenario s = open_field(40, 10);
  s.start = s.map.center(2, 5);
  s.goal = s.map.center(32, 5);
  const auto out = plan(s);
  ASSERT_TRUE(out.plan) << out.message;
  const double v_lat = 0.8 * s.robot.max_speed;
  EXPECT_NEAR(out.plan->lattice_arrival_time, 30 * 0.25 / v_lat, 1e-9);
  EXPECT_EQ(out.expansions, 30u);  // the true-distance heuristic leads straight there
  expect_valid_plan(s, *out.plan);
  EXPECT_NEAR(out.plan->length_m, 7.5, 0.02);
}

TEST(Sipp, WaitsOrDetoursForACrossingObstacleAndKeepsTheSafetyDistance) {
  Scenario s = open_field(40, 21);
  s.start = s.map.center(2, 10);
  s.goal = s.map.center(37, 10);
  const Scenario free = s;
  // An obstacle sweeping down across the corridor just when the robot would pass.
  s.obstacles.push_back({"crosser", 0.4, {{0.0, 5.0, 5.0}, {6.0, 5.0, 5.0}, {9.0, 5.0, 0.0}}});
  const auto a = plan(free);
  const auto b = plan(s);
  ASSERT_TRUE(a.plan && b.plan);
  EXPECT_GT(b.plan->lattice_arrival_time, a.plan->lattice_arrival_time);
  expect_valid_plan(s, *b.plan);
}

TEST(Sipp, SameArrivalAsSpaceTimeAStarOnRandomScenarios) {
  int compared = 0, check_differs = 0;
  for (const Heuristic hk : {Heuristic::kTrueDistance, Heuristic::kOctile}) {
    for (std::uint64_t seed = 1; seed <= 6; ++seed) {
      RandomScenarioSettings rs;
      rs.size = 48;
      rs.obstacles = 25;
      rs.resolution = 0.25;
      rs.horizon_s = 100;
      rs.seed = seed;
      const Scenario sc = random_scenario(rs);
      PlannerSettings ps;
      ps.heuristic = hk;
      const auto sipp = plan(sc, ps);
      ps.algorithm = Algorithm::kAstar;
      const auto astar = plan(sc, ps);
      SCOPED_TRACE(::testing::Message() << "seed " << seed
                                        << (hk == Heuristic::kOctile ? " octile" : " true distance"));
      // Among equally fast lattice paths the two may pick different ones, and the continuous
      // check may reject one of them: then that planner repairs (a larger margin) or reports the
      // check as its reason. Where both were accepted at the same margin, the arrival is the same.
      if (sipp.plan.has_value() != astar.plan.has_value()) {
        EXPECT_EQ((sipp.plan ? astar : sipp).reason, NoPathReason::kSafetyCheck);
        ++check_differs;
        continue;
      }
      if (!sipp.plan) continue;
      ASSERT_GT(sipp.plan->attempts, 0);
      if (sipp.plan->attempts != astar.plan->attempts) {
        ++check_differs;
        continue;
      }
      ++compared;
      EXPECT_NEAR(sipp.plan->lattice_arrival_time, astar.plan->lattice_arrival_time, 1e-9);
      EXPECT_LE(sipp.expansions, astar.expansions);
      expect_valid_plan(sc, *sipp.plan);
      if (hk == Heuristic::kOctile) {
        // The weaker heuristic finds the same optimum as the true-distance one.
        PlannerSettings strong;
        const auto s2 = plan(sc, strong);
        ASSERT_TRUE(s2.plan.has_value());
        EXPECT_NEAR(s2.plan->lattice_arrival_time, sipp.plan->lattice_arrival_time, 1e-9);
      }
    }
  }
  EXPECT_GE(compared, 10);  // of 12: all 12 on this build
  EXPECT_LE(check_differs, 2);
}

TEST(CheckTrajectory, ClearanceEqualsDenseSamplingForEveryObstacle) {
  // The closed-form, chunk-pruned clearance against brute force: the robot and every obstacle
  // sampled each millisecond. The sampled minimum can only be larger, by at most the relative
  // motion within half a millisecond.
  std::size_t checked = 0;
  for (std::uint64_t seed = 1; seed <= 3; ++seed) {
    RandomScenarioSettings rs;
    rs.size = 64;
    rs.obstacles = 30;
    rs.horizon_s = 120;
    rs.seed = seed;
    const Scenario sc = random_scenario(rs);
    const auto out = plan(sc, PlannerSettings{});
    if (!out.plan) continue;
    const Plan& p = *out.plan;
    ASSERT_EQ(p.min_clearance_m.size(), sc.obstacles.size());
    for (std::size_t oi = 0; oi < sc.obstacles.size(); ++oi) {
      const auto& o = sc.obstacles[oi];
      double brute = std::numeric_limits<double>::infinity();
      std::size_t i = 0;
      for (double t = p.trajectory.front().t; t <= p.trajectory.back().t; t += 1e-3) {
        while (i + 2 < p.trajectory.size() && p.trajectory[i + 1].t <= t) ++i;
        const auto& a = p.trajectory[i];
        const auto& b = p.trajectory[i + 1];
        const double u = std::clamp((t - a.t) / (b.t - a.t), 0.0, 1.0);
        const Eigen::Vector2d r = a.p + u * (b.p - a.p);
        brute = std::min(brute, (r - o.position(t)).norm() - o.radius - sc.robot.radius);
      }
      SCOPED_TRACE(::testing::Message() << "seed " << seed << " obstacle " << oi);
      EXPECT_LE(p.min_clearance_m[oi], brute + 1e-9);
      EXPECT_GE(p.min_clearance_m[oi], brute - 0.5e-3 * (sc.robot.max_speed + 5.0) - 1e-9);
      ++checked;
    }
  }
  EXPECT_GE(checked, 30u);
}

TEST(Sipp, EnergyObjectiveMatchesAStarAndNeverCostsMoreEnergyThanTheFastestPlan) {
  for (std::uint64_t seed = 1; seed <= 4; ++seed) {
    RandomScenarioSettings rs;
    rs.size = 40;
    rs.obstacles = 20;
    rs.horizon_s = 100;
    rs.seed = seed;
    Scenario sc = random_scenario(rs);
    sc.objective = Objective::kEnergy;
    sc.idle_weight = 0.05;
    PlannerSettings ps;
    const auto e = plan(sc, ps);
    ps.algorithm = Algorithm::kAstar;
    const auto ea = plan(sc, ps);
    // The lazily found true distance against the textbook octile bound: the same optimum.
    PlannerSettings weak;
    weak.heuristic = Heuristic::kOctile;
    const auto eo = plan(sc, weak);
    sc.objective = Objective::kTime;
    ps.algorithm = Algorithm::kSipp;
    const auto t = plan(sc, ps);
    ASSERT_EQ(e.plan.has_value(), eo.plan.has_value()) << "seed " << seed;
    if (e.plan && e.plan->attempts == eo.plan->attempts) {
      EXPECT_NEAR(lattice_energy(sc, *e.plan), lattice_energy(sc, *eo.plan), 1e-6) << "seed " << seed;
    }
    if (!e.plan || !t.plan || !ea.plan) continue;
    // On the lattice: the energy plan's energy is at most the fastest plan's, and it is not faster.
    const double e_lat = lattice_energy(sc, *e.plan);
    EXPECT_LE(e_lat, lattice_energy(sc, *t.plan) + 1e-6) << "seed " << seed;
    EXPECT_GE(e.plan->lattice_arrival_time, t.plan->lattice_arrival_time - 1e-9) << "seed " << seed;
    EXPECT_NEAR(e_lat, lattice_energy(sc, *ea.plan), 1e-6) << "seed " << seed;
  }
}

TEST(Sipp, NoPathReasons) {
  Scenario s = open_field(30, 20);
  s.start = s.map.center(3, 10);
  s.goal = s.map.center(26, 10);
  for (int y = 0; y < 20; ++y) s.map.occupied[static_cast<std::size_t>(y * 30 + 15)] = 1;  // a full wall
  auto out = plan(s);
  EXPECT_FALSE(out.plan);
  EXPECT_EQ(out.reason, NoPathReason::kBlocked);
  EXPECT_THAT(out.message, HasSubstr("static map separates"));
  s = open_field(30, 20);
  s.start = s.map.center(3, 10);
  s.goal = s.map.center(26, 10);
  s.horizon_s = 3.0;  // 5.75 m at 0.64 m/s takes 9 s
  out = plan(s);
  EXPECT_FALSE(out.plan);
  EXPECT_EQ(out.reason, NoPathReason::kHorizon);
  // A repair only grows the margin, so a failed search is not repeated: the repairs cost nothing.
  PlannerSettings no_repairs;
  no_repairs.repairs = 0;
  const auto once = plan(s, no_repairs);
  EXPECT_EQ(once.reason, NoPathReason::kHorizon);
  EXPECT_GT(out.expansions, 0U);
  EXPECT_EQ(out.expansions, once.expansions);
}

TEST(Replanner, PlansAroundAnObstacleThatAppearsOnTheWayContinuingTheMotion) {
  Scenario s = open_field(40, 21);
  s.start = s.map.center(2, 10);
  s.goal = s.map.center(37, 10);
  Replanner rp(s, PlannerSettings{});
  const auto first = rp.replan(s.start, 0.0);
  ASSERT_TRUE(first.plan);
  // On the way, cruising, a new prediction: an obstacle parked on the straight line ahead.
  const TrajectorySample now = sample_at(*first.plan, 4.0);
  ASSERT_GT(now.v.norm(), 0.3);
  rp.update_obstacles({{"parked", 0.5, {{0.0, 7.0, 2.6}}}});
  const auto moving = rp.replan(now.p, now.t, now.v);
  ASSERT_TRUE(moving.plan) << moving.message;
  const auto& tr = moving.plan->trajectory;
  EXPECT_TRUE(tr.front().p.isApprox(now.p));
  EXPECT_TRUE(tr.front().v.isApprox(now.v));  // the motion continues: no jump in velocity
  Scenario from_here = rp.scenario();
  from_here.start = now.p;
  from_here.start_time = now.t;
  from_here.start_velocity = now.v;
  expect_valid_plan(from_here, *moving.plan);  // max_accel holds from the first sample on
  EXPECT_GT(moving.plan->min_clearance_dynamic(), s.safety_m);
  // From rest instead (a robot that stopped), valid too; for the moving robot it would begin with
  // a velocity jump it cannot make.
  const auto at_rest = rp.replan(now.p, now.t);
  ASSERT_TRUE(at_rest.plan) << at_rest.message;
  from_here.start_velocity.setZero();
  expect_valid_plan(from_here, *at_rest.plan);
  EXPECT_EQ(at_rest.plan->trajectory.front().v, Eigen::Vector2d::Zero());
  EXPECT_GT(now.v.norm() / 0.05, s.robot.max_accel);
  // Faster than the robot can go: an error naming the field.
  try {
    (void)rp.replan(now.p, now.t, {2.0, 0.0});
    ADD_FAILURE() << "no error";
  } catch (const InvalidArgument& e) {
    EXPECT_THAT(e.what(), HasSubstr("start_velocity"));
  }
}

TEST(PlannerSettings, EveryFieldOutOfRangeIsRefusedByName) {
  EXPECT_NO_THROW(PlannerSettings{}.validate());
  const auto expect_named = [](const char* field, const std::function<void(PlannerSettings&)>& set) {
    PlannerSettings st;
    set(st);
    try {
      st.validate();
      ADD_FAILURE() << field << ": no error";
    } catch (const InvalidArgument& e) {
      EXPECT_THAT(e.what(), HasSubstr(field));
    }
  };
  expect_named("lattice_speed_fraction", [](PlannerSettings& s) { s.lattice_speed_fraction = 0.0; });
  expect_named("lattice_speed_fraction", [](PlannerSettings& s) { s.lattice_speed_fraction = 1.5; });
  expect_named("steps_per_cell", [](PlannerSettings& s) { s.steps_per_cell = 0; });
  expect_named("steps_per_cell", [](PlannerSettings& s) { s.steps_per_cell = 257; });
  expect_named("margin_m", [](PlannerSettings& s) { s.margin_m = -0.1; });
  expect_named("margin_m", [](PlannerSettings& s) { s.margin_m = std::numeric_limits<double>::infinity(); });
  expect_named("repairs", [](PlannerSettings& s) { s.repairs = -1; });
  expect_named("repairs", [](PlannerSettings& s) { s.repairs = 17; });
  expect_named("max_expansions", [](PlannerSettings& s) { s.max_expansions = 0; });
  expect_named("sample_dt", [](PlannerSettings& s) { s.sample_dt = 0.0; });
  expect_named("sample_dt", [](PlannerSettings& s) { s.sample_dt = std::nan(""); });
  // plan() validates them before planning: repairs = -1 is an error, not "no path".
  PlannerSettings bad;
  bad.repairs = -1;
  Scenario field = open_field(40, 40);
  field.start = {1.0, 1.0};
  field.goal = {8.0, 8.0};
  EXPECT_THROW((void)plan(field, bad), InvalidArgument);
  // A margin given is used as it is.
  PlannerSettings wide;
  wide.margin_m = 0.5;
  const auto o = plan(field, wide);
  ASSERT_TRUE(o.plan.has_value());
  EXPECT_GE(o.plan->margin_m, 0.5);
}

TEST(RandomScenario, TheSolvableOneIsSolvedAndReadsBackFromItsFile) {
  planning::RandomScenarioSettings rs;
  rs.obstacles = 10;
  rs.size = 48;
  rs.seed = 3;
  const Scenario sc = planning::solvable_random_scenario(rs);
  EXPECT_TRUE(planning::plan(sc).plan.has_value());
  const fs::path d = fresh_dir();
  planning::write_scenario(d / "scenario.json", sc);
  const Scenario back = planning::read_scenario(d / "scenario.json");
  ASSERT_EQ(back.obstacles.size(), sc.obstacles.size());
  EXPECT_EQ(back.map.occupied, sc.map.occupied);
  EXPECT_TRUE(planning::plan(back).plan.has_value());
}

TEST(Obstacles, WrittenObstaclesReadBack) {
  const fs::path d = fresh_dir();
  std::vector<MovingObstacle> obs(2);
  obs[0] = {"seen1", 0.4, {{0.0, 1.0, 2.0}, {1.5, 2.0, 2.5}}};
  obs[1] = {"seen2", 0.1, {{0.5, -1.0, 0.0}, {2.0, -1.0, 3.0}, {4.0, 0.0, 3.0}}};
  planning::write_obstacles(d / "obstacles.json", obs, 299792458.0, "test");
  const auto back = planning::read_obstacles(d / "obstacles.json");
  ASSERT_EQ(back.size(), 2u);
  for (std::size_t i = 0; i < 2; ++i) {
    EXPECT_EQ(back[i].id, obs[i].id);
    EXPECT_EQ(back[i].radius, obs[i].radius);
    EXPECT_EQ(back[i].waypoints, obs[i].waypoints);
  }
}

}  // namespace
}  // namespace nav4d::test
