#include <gtest/gtest.h>

#include <cmath>
#include <string>
#include <vector>
import mimic.core;
import mimic.envs.point_maze;

namespace pm = mimic::envs::point_maze;

TEST(PointMazeMaze, BuiltinMapsMatchGymnasiumRobotics) {
  const std::vector<std::string> medium = {"########", "#..##..#", "#..#...#", "##...###",
                                           "#..#...#", "#.#..#.#", "#...#..#", "########"};
  EXPECT_EQ(pm::MazeMap::builtin(pm::MazeId::medium).text(), medium);
  const pm::MazeMap u = pm::MazeMap::builtin(pm::MazeId::umaze);
  EXPECT_EQ(u.rows(), 5);
  EXPECT_EQ(u.cols(), 5);
  const pm::MazeMap large = pm::MazeMap::builtin(pm::MazeId::large);
  EXPECT_EQ(large.rows(), 9);
  EXPECT_EQ(large.cols(), 12);
  EXPECT_EQ(large.text()[6], "##.#.#.#.###");
  const pm::MazeMap open = pm::MazeMap::builtin(pm::MazeId::open);
  EXPECT_EQ(open.rows(), 5);
  EXPECT_EQ(open.cols(), 7);
  EXPECT_EQ(pm::default_max_steps(pm::MazeId::umaze), 300);
  EXPECT_EQ(pm::default_max_steps(pm::MazeId::open), 300);
  EXPECT_EQ(pm::default_max_steps(pm::MazeId::medium), 600);
  EXPECT_EQ(pm::default_max_steps(pm::MazeId::large), 800);
  EXPECT_EQ(pm::maze_from_name("large-diverse-gr"), pm::MazeId::large_diverse_gr);
  EXPECT_FALSE(pm::maze_from_name("huge").has_value());
}

TEST(PointMazeMaze, CellCentresFollowMakeMaze) {
  struct Case {
    pm::MazeId id;
    double x0, y0;  // centre of cell (0, 0)
  };
  for (const Case c : {Case{pm::MazeId::umaze, -2, 2}, Case{pm::MazeId::open, -3, 2},
                       Case{pm::MazeId::medium, -3.5, 3.5}, Case{pm::MazeId::large, -5.5, 4}}) {
    const pm::MazeMap m = pm::MazeMap::builtin(c.id);
    for (int i = 0; i < m.rows(); ++i) {
      for (int j = 0; j < m.cols(); ++j) {
        const pm::Xy p = m.cell_center({i, j});
        EXPECT_EQ(p.x, c.x0 + j);
        EXPECT_EQ(p.y, c.y0 - i);
        EXPECT_EQ(m.cell_of(p), (pm::Cell{i, j}));
        EXPECT_EQ(m.cell_of({p.x + 0.49, p.y - 0.49}), (pm::Cell{i, j}));
      }
    }
  }
  // Floor rounding on a corner: the course goal (−2, 2) is in cell (2, 2) of MEDIUM.
  EXPECT_EQ(pm::MazeMap::builtin(pm::MazeId::medium).cell_of({-2.0, 2.0}), (pm::Cell{2, 2}));
  // Outside the map is wall.
  EXPECT_TRUE(pm::MazeMap::builtin(pm::MazeId::umaze).is_wall({-1, 2}));
  EXPECT_TRUE(pm::MazeMap::builtin(pm::MazeId::umaze).is_wall({2, 5}));
}

TEST(PointMazeMaze, CandidatesFollowTheLetterRules) {
  // No letters: every empty cell, row-major, for both.
  const pm::MazeMap u = pm::MazeMap::builtin(pm::MazeId::umaze);
  ASSERT_EQ(u.goal_candidates().size(), 7u);
  EXPECT_EQ(u.goal_candidates()[0].x, -1.0);
  EXPECT_EQ(u.goal_candidates()[0].y, 1.0);
  EXPECT_EQ(u.goal_candidates()[3].x, 1.0);  // (2, 3)
  EXPECT_EQ(u.goal_candidates()[3].y, 0.0);
  EXPECT_EQ(u.reset_candidates().size(), 7u);
  // 'r' and 'g' only: goals are the g cells, resets the r cells.
  const pm::MazeMap mg = pm::MazeMap::builtin(pm::MazeId::medium_diverse_g);
  const pm::MazeMap medium = pm::MazeMap::builtin(pm::MazeId::medium);
  ASSERT_EQ(mg.goal_candidates().size(), 3u);
  EXPECT_EQ(mg.cell_of(mg.goal_candidates()[0]), (pm::Cell{2, 6}));
  EXPECT_EQ(mg.cell_of(mg.goal_candidates()[1]), (pm::Cell{5, 1}));
  EXPECT_EQ(mg.cell_of(mg.goal_candidates()[2]), (pm::Cell{6, 5}));
  ASSERT_EQ(mg.reset_candidates().size(), 1u);
  EXPECT_EQ(mg.cell_of(mg.reset_candidates()[0]), (pm::Cell{1, 1}));
  EXPECT_EQ(mg.wall_mask(), medium.wall_mask());
  // 'c' cells are appended to both.
  const pm::MazeMap mgr = pm::MazeMap::builtin(pm::MazeId::medium_diverse_gr);
  EXPECT_EQ(mgr.goal_candidates().size(), 4u);
  EXPECT_EQ(mgr.reset_candidates().size(), 4u);
  // Only 'r' and 'g' in OPEN_DIVERSE_G: 1 reset cell, 14 goals.
  const pm::MazeMap og = pm::MazeMap::builtin(pm::MazeId::open_diverse_g);
  EXPECT_EQ(og.goal_candidates().size(), 14u);
  EXPECT_EQ(og.reset_candidates().size(), 1u);
  // Only 'g' cells: every empty cell is a reset candidate.
  const auto only_g = pm::MazeMap::parse({"####", "#.g#", "#..#", "####"});
  ASSERT_TRUE(only_g.has_value());
  EXPECT_EQ(only_g->goal_candidates().size(), 1u);
  EXPECT_EQ(only_g->reset_candidates().size(), 3u);
}

TEST(PointMazeMaze, ParseRejectsBadMaps) {
  const auto ragged = pm::MazeMap::parse({"###", "#.", "###"});
  ASSERT_FALSE(ragged.has_value());
  EXPECT_NE(ragged.error().message.find("row 1"), std::string::npos);
  const auto bad = pm::MazeMap::parse({"###", "#x#", "###"});
  ASSERT_FALSE(bad.has_value());
  EXPECT_NE(bad.error().message.find("'x'"), std::string::npos);
  EXPECT_FALSE(pm::MazeMap::parse({"###", "###"}).has_value());  // no free cell
  EXPECT_FALSE(pm::MazeMap::parse({}).has_value());
}

namespace {

// The lattice coordinate of a loop vertex must be an integer ± inset.
bool near_lattice(double v, double inset) {
  const double f = v - std::round(v);
  return std::abs(std::abs(f) - inset) < 1e-12;
}

}  // namespace

TEST(PointMazeMaze, WallLoopsTraceEveryFaceOnceInsetIntoTheWall) {
  constexpr double kInset = 0.0035;
  for (pm::MazeId id : {pm::MazeId::umaze, pm::MazeId::open, pm::MazeId::medium, pm::MazeId::large}) {
    const pm::MazeMap m = pm::MazeMap::builtin(id);
    const auto loops = pm::wall_loops(m, kInset);
    double length = 0.0;
    for (const auto& loop : loops) {
      ASSERT_GE(loop.size(), 4u);
      for (std::size_t k = 0; k < loop.size(); ++k) {
        const pm::Xy a = loop[k], b = loop[(k + 1) % loop.size()], c = loop[(k + 2) % loop.size()];
        // Lattice frame offsets: x + cols/2 and y − rows/2 are integers for cell corners.
        EXPECT_TRUE(near_lattice(a.x + m.cols() / 2.0, kInset) && near_lattice(a.y - m.rows() / 2.0, kInset));
        const double dx = b.x - a.x, dy = b.y - a.y;
        ASSERT_TRUE((dx == 0.0) != (dy == 0.0)) << "edges are axis-aligned and non-degenerate";
        const double ex = c.x - b.x, ey = c.y - b.y;
        EXPECT_NE(dx * ey - dy * ex, 0.0) << "collinear runs are merged";
        length += std::abs(dx) + std::abs(dy);
        // Free space on the right of the edge, wall on the left, at the edge's midpoint.
        const double len = std::abs(dx) + std::abs(dy), nx = dy / len, ny = -dx / len;
        const pm::Xy mid{(a.x + b.x) / 2, (a.y + b.y) / 2};
        EXPECT_FALSE(m.is_wall(m.cell_of({mid.x + 0.1 * nx, mid.y + 0.1 * ny})));
        EXPECT_TRUE(m.is_wall(m.cell_of({mid.x - 0.1 * nx, mid.y - 0.1 * ny})));
      }
    }
    // Every wall/free face once: total length = number of faces (up to the inset corrections).
    int faces = 0;
    for (int i = 0; i < m.rows(); ++i) {
      for (int j = 0; j < m.cols(); ++j) {
        if (m.is_wall({i, j})) continue;
        faces += m.is_wall({i - 1, j}) + m.is_wall({i + 1, j}) + m.is_wall({i, j - 1}) + m.is_wall({i, j + 1});
      }
    }
    EXPECT_NEAR(length, faces, 0.2) << pm::maze_name(id);
  }
  // MEDIUM: the border walls plus three free-standing blocks, two of them touching diagonally
  // (4,3)/(5,2): separate loops, kept 2·inset apart.
  const auto medium = pm::wall_loops(pm::MazeMap::builtin(pm::MazeId::medium), kInset);
  EXPECT_EQ(medium.size(), 4u);
  EXPECT_EQ(pm::wall_loops(pm::MazeMap::builtin(pm::MazeId::umaze), kInset).size(), 1u);
}

// docs/environments.md §5.3 (both planners agree).
TEST(PointMazePlanner, GoldenPaths) {
  auto path = [](pm::MazeId id, pm::Cell s, pm::Cell g) {
    pm::QIterationPlanner p(pm::MazeMap::builtin(id));
    std::vector<std::pair<int, int>> out;
    for (const pm::Cell c : p.path(s, g)) out.emplace_back(c.row, c.col);
    return out;
  };
  using P = std::vector<std::pair<int, int>>;
  EXPECT_EQ(path(pm::MazeId::umaze, {3, 1}, {1, 1}), (P{{3, 1}, {3, 2}, {3, 3}, {2, 3}, {1, 3}, {1, 2}, {1, 1}}));
  EXPECT_EQ(path(pm::MazeId::medium, {1, 1}, {6, 6}),
            (P{{1, 1}, {1, 2}, {2, 2}, {3, 2}, {3, 3}, {3, 4}, {4, 4}, {4, 5}, {4, 6}, {5, 6}, {6, 6}}));
  EXPECT_EQ(path(pm::MazeId::large, {1, 1}, {7, 9}), (P{{1, 1},
                                                        {1, 2},
                                                        {1, 3},
                                                        {1, 4},
                                                        {2, 4},
                                                        {3, 4},
                                                        {3, 5},
                                                        {3, 6},
                                                        {4, 6},
                                                        {5, 6},
                                                        {5, 7},
                                                        {5, 8},
                                                        {6, 8},
                                                        {7, 8},
                                                        {7, 9}}));
  EXPECT_EQ(path(pm::MazeId::large, {7, 1}, {1, 10}), (P{{7, 1},
                                                         {7, 2},
                                                         {6, 2},
                                                         {5, 2},
                                                         {5, 1},
                                                         {4, 1},
                                                         {3, 1},
                                                         {3, 2},
                                                         {3, 3},
                                                         {3, 4},
                                                         {3, 5},
                                                         {3, 6},
                                                         {2, 6},
                                                         {1, 6},
                                                         {1, 7},
                                                         {1, 8},
                                                         {1, 9},
                                                         {1, 10}}));
}

// The greedy path is a shortest path (BFS distance) between every pair of free cells.
TEST(PointMazePlanner, PathsAreShortestOnEveryMap) {
  for (pm::MazeId id : {pm::MazeId::umaze, pm::MazeId::open, pm::MazeId::medium, pm::MazeId::large}) {
    const pm::MazeMap m = pm::MazeMap::builtin(id);
    pm::QIterationPlanner planner(m);
    std::vector<pm::Cell> free;
    for (int i = 0; i < m.rows(); ++i) {
      for (int j = 0; j < m.cols(); ++j) {
        if (!m.is_wall({i, j})) free.push_back({i, j});
      }
    }
    for (const pm::Cell g : free) {
      // BFS distances to g.
      std::vector<int> dist(m.rows() * m.cols(), -1);
      std::vector<pm::Cell> queue{g};
      dist[g.row * m.cols() + g.col] = 0;
      for (std::size_t q = 0; q < queue.size(); ++q) {
        const pm::Cell c = queue[q];
        for (const pm::Cell n : {pm::Cell{c.row, c.col + 1}, pm::Cell{c.row, c.col - 1}, pm::Cell{c.row - 1, c.col},
                                 pm::Cell{c.row + 1, c.col}}) {
          if (m.is_wall(n) || dist[n.row * m.cols() + n.col] >= 0) continue;
          dist[n.row * m.cols() + n.col] = dist[c.row * m.cols() + c.col] + 1;
          queue.push_back(n);
        }
      }
      for (const pm::Cell s : free) {
        if (s == g) continue;
        const auto p = planner.path(s, g);
        ASSERT_EQ(static_cast<int>(p.size()) - 1, dist[s.row * m.cols() + s.col]) << pm::maze_name(id);
        EXPECT_EQ(p.back(), g);
      }
    }
  }
}

TEST(PointMazePlanner, StartInTheGoalCellDetoursLikeTheScript) {
  pm::QIterationPlanner p(pm::MazeMap::builtin(pm::MazeId::umaze));
  const auto path = p.path({1, 1}, {1, 1});
  ASSERT_EQ(path.size(), 3u);
  EXPECT_EQ(path[1], (pm::Cell{1, 2}));  // out to the only neighbour ...
  EXPECT_EQ(path[2], (pm::Cell{1, 1}));  // ... and back
}
