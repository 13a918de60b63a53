module;
#include <array>
#include <cmath>
#include <cstdint>
#include <map>
#include <optional>
#include <string>
#include <string_view>
#include <utility>
#include <vector>
module mimic.envs.point_maze;
import mimic.core;

namespace mimic::envs::point_maze {

namespace {

struct MapText {
  MazeId id;
  std::string_view name;
  std::array<std::string_view, 9> rows;  // unused trailing rows are empty
  int max_steps;
};

// Gymnasium-Robotics maps.py, transcribed: '#' = 1, '.' = 0, letters as they are.
constexpr MapText kMaps[] = {
    {MazeId::umaze, "umaze", {"#####", "#...#", "###.#", "#...#", "#####"}, 300},
    {MazeId::open, "open", {"#######", "#.....#", "#.....#", "#.....#", "#######"}, 300},
    {MazeId::medium,
     "medium",
     {"########", "#..##..#", "#..#...#", "##...###", "#..#...#", "#.#..#.#", "#...#..#", "########"},
     600},
    {MazeId::large,
     "large",
     {"############", "#....#.....#", "#.##.#.#.#.#", "#......#...#", "#.####.###.#", "#..#.#.....#", "##.#.#.#.###",
      "#..#...#...#", "############"},
     800},
    {MazeId::open_diverse_g, "open-diverse-g", {"#######", "#rgggg#", "#ggggg#", "#ggggg#", "#######"}, 300},
    {MazeId::open_diverse_gr, "open-diverse-gr", {"#######", "#ccccc#", "#ccccc#", "#ccccc#", "#######"}, 300},
    {MazeId::medium_diverse_g,
     "medium-diverse-g",
     {"########", "#r.##..#", "#..#..g#", "##...###", "#..#...#", "#g#..#.#", "#...#g.#", "########"},
     600},
    {MazeId::medium_diverse_gr,
     "medium-diverse-gr",
     {"########", "#c.##..#", "#..#..c#", "##...###", "#..#...#", "#c#..#.#", "#...#c.#", "########"},
     600},
    {MazeId::large_diverse_g,
     "large-diverse-g",
     {"############", "#r...#g....#", "#.##.#.#.#.#", "#....g.#..g#", "#.####.###.#", "#.g#.#.....#", "##.#.#.#.###",
      "#..#g.g#.g.#", "############"},
     800},
    {MazeId::large_diverse_gr,
     "large-diverse-gr",
     {"############", "#c...#c....#", "#.##.#.#.#.#", "#....c.#..c#", "#.####.###.#", "#.c#.#.....#", "##.#.#.#.###",
      "#..#c.c#.c.#", "############"},
     800},
};

const MapText& map_text(MazeId id) {
  for (const MapText& m : kMaps) {
    if (m.id == id) return m;
  }
  core::fail("point_maze: unknown MazeId");
}

char kind_char(CellKind k) {
  switch (k) {
    case CellKind::wall:
      return '#';
    case CellKind::empty:
      return '.';
    case CellKind::reset:
      return 'r';
    case CellKind::goal:
      return 'g';
    case CellKind::combined:
      return 'c';
  }
  return '?';
}

}  // namespace

core::Expected<MazeMap> MazeMap::parse(const std::vector<std::string>& rows, double scale) {
  if (rows.empty() || rows[0].empty()) return core::make_error(core::ErrorCode::invalid_argument, "maze map is empty");
  if (!(scale > 0.0) || !std::isfinite(scale)) {
    return core::make_error(core::ErrorCode::invalid_argument, "maze scale must be positive and finite");
  }
  MazeMap m;
  m.rows_ = static_cast<int>(rows.size());
  m.cols_ = static_cast<int>(rows[0].size());
  m.scale_ = scale;
  m.cells_.reserve(static_cast<std::size_t>(m.rows_) * m.cols_);
  for (std::size_t i = 0; i < rows.size(); ++i) {
    if (static_cast<int>(rows[i].size()) != m.cols_) {
      return core::make_error(core::ErrorCode::invalid_argument, "maze map row " + std::to_string(i) + " has " +
                                                                     std::to_string(rows[i].size()) +
                                                                     " cells, row 0 has " + std::to_string(m.cols_));
    }
    for (char ch : rows[i]) {
      switch (ch) {
        case '#':
        case '1':
          m.cells_.push_back(CellKind::wall);
          break;
        case '.':
        case '0':
          m.cells_.push_back(CellKind::empty);
          break;
        case 'r':
          m.cells_.push_back(CellKind::reset);
          break;
        case 'g':
          m.cells_.push_back(CellKind::goal);
          break;
        case 'c':
          m.cells_.push_back(CellKind::combined);
          break;
        default:
          return core::make_error(core::ErrorCode::invalid_argument,
                                  std::string("maze map: unknown cell character '") + ch + "' (use # . r g c)");
      }
    }
  }
  m.build_candidates();
  if (m.goals_.empty() || m.resets_.empty()) {
    return core::make_error(core::ErrorCode::invalid_argument, "maze map has no free cell for the goal or the reset");
  }
  return m;
}

MazeMap MazeMap::builtin(MazeId id) {
  const MapText& t = map_text(id);
  std::vector<std::string> rows;
  for (std::string_view r : t.rows) {
    if (!r.empty()) rows.emplace_back(r);
  }
  return std::move(parse(rows).value());
}

CellKind MazeMap::kind(Cell c) const {
  if (c.row < 0 || c.row >= rows_ || c.col < 0 || c.col >= cols_) return CellKind::wall;
  return cells_[static_cast<std::size_t>(c.row) * cols_ + c.col];
}

std::vector<std::string> MazeMap::text() const {
  std::vector<std::string> out(rows_, std::string(cols_, '#'));
  for (int i = 0; i < rows_; ++i) {
    for (int j = 0; j < cols_; ++j) out[i][j] = kind_char(kind({i, j}));
  }
  return out;
}

std::vector<std::uint8_t> MazeMap::wall_mask() const {
  std::vector<std::uint8_t> out(cells_.size());
  for (std::size_t k = 0; k < cells_.size(); ++k) out[k] = cells_[k] == CellKind::wall ? 1 : 0;
  return out;
}

Xy MazeMap::cell_center(Cell c) const {
  const double x_center = cols_ / 2.0 * scale_, y_center = rows_ / 2.0 * scale_;
  return Xy{(c.col + 0.5) * scale_ - x_center, y_center - (c.row + 0.5) * scale_};
}

Cell MazeMap::cell_of(Xy p) const {
  const double x_center = cols_ / 2.0 * scale_, y_center = rows_ / 2.0 * scale_;
  return Cell{static_cast<int>(std::floor((y_center - p.y) / scale_)),
              static_cast<int>(std::floor((p.x + x_center) / scale_))};
}

void MazeMap::build_candidates() {
  // Maze.make_maze: the letter lists, then the fallbacks to empty cells, then 'c' appended to both.
  std::vector<Xy> goal, reset, combined, empty;
  for (int i = 0; i < rows_; ++i) {
    for (int j = 0; j < cols_; ++j) {
      const Xy p = cell_center({i, j});
      switch (kind({i, j})) {
        case CellKind::reset:
          reset.push_back(p);
          break;
        case CellKind::goal:
          goal.push_back(p);
          break;
        case CellKind::combined:
          combined.push_back(p);
          break;
        case CellKind::empty:
          empty.push_back(p);
          break;
        case CellKind::wall:
          break;
      }
    }
  }
  if (goal.empty() && reset.empty() && combined.empty()) {
    combined = empty;
  } else if (reset.empty() && combined.empty()) {
    reset = empty;
  } else if (goal.empty() && combined.empty()) {
    goal = empty;
  }
  goal.insert(goal.end(), combined.begin(), combined.end());
  reset.insert(reset.end(), combined.begin(), combined.end());
  goals_ = std::move(goal);
  resets_ = std::move(reset);
}

int default_max_steps(MazeId id) { return map_text(id).max_steps; }

std::string_view maze_name(MazeId id) { return map_text(id).name; }

std::optional<MazeId> maze_from_name(std::string_view name) {
  for (const MapText& m : kMaps) {
    if (m.name == name) return m.id;
  }
  return std::nullopt;
}

std::vector<std::vector<Xy>> wall_loops(const MazeMap& maze, double inset) {
  // Lattice frame: vertex (X, Y) = (column line, −row line), so cell (i, j) spans
  // X in [j, j+1], Y in [−i−1, −i] and the usual counter-clockwise orientation holds.
  struct Edge {
    int x0, y0, x1, y1;
  };
  std::vector<Edge> edges;
  auto free_cell = [&](int i, int j) {
    return i >= 0 && i < maze.rows() && j >= 0 && j < maze.cols() && !maze.is_wall({i, j});
  };
  // One unit edge per wall/free face, wall on the left. The scan includes a ring of virtual
  // walls around the map so a map with free border cells is still enclosed.
  for (int i = -1; i <= maze.rows(); ++i) {
    for (int j = -1; j <= maze.cols(); ++j) {
      if (free_cell(i, j)) continue;
      if (free_cell(i, j + 1)) edges.push_back({j + 1, -i - 1, j + 1, -i});
      if (free_cell(i, j - 1)) edges.push_back({j, -i, j, -i - 1});
      if (free_cell(i - 1, j)) edges.push_back({j + 1, -i, j, -i});
      if (free_cell(i + 1, j)) edges.push_back({j, -i - 1, j + 1, -i - 1});
    }
  }
  std::map<std::pair<int, int>, std::vector<int>> outgoing;
  for (int e = 0; e < static_cast<int>(edges.size()); ++e) outgoing[{edges[e].x0, edges[e].y0}].push_back(e);

  // Successor of an edge: at a vertex where two wall components touch diagonally there are two
  // ways on; turning left (towards the wall) keeps the components apart, which the inset then
  // separates by 2·inset. Preference: left, straight, right.
  auto successor = [&](int e) {
    const Edge& a = edges[e];
    const int dx = a.x1 - a.x0, dy = a.y1 - a.y0;
    const std::array<std::pair<int, int>, 3> prefs = {{{-dy, dx}, {dx, dy}, {dy, -dx}}};
    const std::vector<int>& out = outgoing.at({a.x1, a.y1});
    for (const auto& [px, py] : prefs) {
      for (int n : out) {
        if (edges[n].x1 - edges[n].x0 == px && edges[n].y1 - edges[n].y0 == py) return n;
      }
    }
    core::fail("wall_loops: open boundary");
  };

  const double s = maze.scale();
  const double x_center = maze.cols() / 2.0 * s, y_center = maze.rows() / 2.0 * s;
  std::vector<char> used(edges.size(), 0);
  std::vector<std::vector<Xy>> loops;
  for (int e0 = 0; e0 < static_cast<int>(edges.size()); ++e0) {
    if (used[e0]) continue;
    std::vector<int> cycle;
    for (int e = e0; !used[e]; e = successor(e)) {
      used[e] = 1;
      cycle.push_back(e);
    }
    std::vector<Xy> loop;
    const std::size_t n = cycle.size();
    for (std::size_t k = 0; k < n; ++k) {
      const Edge& in = edges[cycle[(k + n - 1) % n]];
      const Edge& out = edges[cycle[k]];
      const int ix = in.x1 - in.x0, iy = in.y1 - in.y0, ox = out.x1 - out.x0, oy = out.y1 - out.y0;
      if (ix == ox && iy == oy) continue;  // collinear: merge the run
      // Both edges move `inset` along their left normals (into the wall); the corner moves by the sum.
      const double cx = out.x0 * s - x_center + inset * (-iy - oy);
      const double cy = out.y0 * s + y_center + inset * (ix + ox);
      loop.push_back(Xy{cx, cy});
    }
    loops.push_back(std::move(loop));
  }
  return loops;
}

}  // namespace mimic::envs::point_maze
