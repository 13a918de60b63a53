module;
#include <cstdint>
#include <optional>
#include <string>
#include <string_view>
#include <vector>
export module mimic.envs.point_maze:maze;
import mimic.core;

export namespace mimic::envs::point_maze {

/// A point in the maze plane (metres).
struct Xy {
  double x = 0.0;
  double y = 0.0;
};

/// A maze cell as (row, col): row i counts from the top, column j from the left.
struct Cell {
  int row = 0;
  int col = 0;
  friend bool operator==(const Cell&, const Cell&) = default;
};

/// What a map character means (Gymnasium-Robotics maps.py: 1, 0, "r", "g", "c").
enum class CellKind : std::uint8_t { wall, empty, reset, goal, combined };

/// The built-in maps (docs/environments.md §4.3).
enum class MazeId {
  umaze,
  open,
  medium,
  large,
  open_diverse_g,
  open_diverse_gr,
  medium_diverse_g,
  medium_diverse_gr,
  large_diverse_g,
  large_diverse_gr,
};

/// A maze map and its geometry (Maze.make_maze with scaling `scale`). Cell (i, j) is centred at
/// x = (j + 0.5)·s − cols·s/2, y = rows·s/2 − (i + 0.5)·s.
class MazeMap {
 public:
  /// Parses rows of '#' (wall), '.' (empty), 'r', 'g', 'c'; all rows the same length.
  static core::Expected<MazeMap> parse(const std::vector<std::string>& rows, double scale = 1.0);
  /// A built-in map.
  static MazeMap builtin(MazeId id);

  /// Rows (H).
  [[nodiscard]] int rows() const { return rows_; }
  /// Columns (W).
  [[nodiscard]] int cols() const { return cols_; }
  /// Cell size in metres.
  [[nodiscard]] double scale() const { return scale_; }
  /// The kind of cell (i, j); cells outside the map count as walls.
  [[nodiscard]] CellKind kind(Cell c) const;
  /// True for wall cells and for every cell outside the map.
  [[nodiscard]] bool is_wall(Cell c) const { return kind(c) == CellKind::wall; }
  /// The map as text rows ('#', '.', 'r', 'g', 'c').
  [[nodiscard]] std::vector<std::string> text() const;
  /// (rows x cols) 1 for wall cells, row-major (what a renderer draws).
  [[nodiscard]] std::vector<std::uint8_t> wall_mask() const;

  /// Centre of cell `c` (cell_rowcol_to_xy).
  [[nodiscard]] Xy cell_center(Cell c) const;
  /// The cell containing `p` with floor rounding (cell_xy_to_rowcol); may lie outside the map.
  [[nodiscard]] Cell cell_of(Xy p) const;

  /// Goal candidates' centres in Gymnasium-Robotics order: 'g' cells (or every empty cell when the
  /// map has only 'r' cells, or no letters at all), then the 'c' cells, row-major.
  [[nodiscard]] const std::vector<Xy>& goal_candidates() const { return goals_; }
  /// Reset candidates' centres in the same order rules ('r' cells or empty cells, then 'c').
  [[nodiscard]] const std::vector<Xy>& reset_candidates() const { return resets_; }

 private:
  void build_candidates();
  int rows_ = 0;
  int cols_ = 0;
  double scale_ = 1.0;
  std::vector<CellKind> cells_;  // (rows x cols)
  std::vector<Xy> goals_;
  std::vector<Xy> resets_;
};

/// The Gymnasium-Robotics v3 episode cap of a built-in map: 300 (U, open), 600 (medium), 800 (large).
int default_max_steps(MazeId id);

/// Short lower-case name of a built-in map ("umaze", "medium-diverse-g").
std::string_view maze_name(MazeId id);

/// The built-in map called `name` (maze_name), if any.
std::optional<MazeId> maze_from_name(std::string_view name);

/// The boundary between wall and free cells as closed loops, each wall component (4-connected,
/// with everything outside the map counting as wall) traversed counter-clockwise around the
/// wall, so free space lies on the right of every edge. Collinear runs are merged into single
/// edges (nothing for a ball to snag on) and every edge is moved `inset` metres into the wall.
std::vector<std::vector<Xy>> wall_loops(const MazeMap& maze, double inset);

}  // namespace mimic::envs::point_maze
