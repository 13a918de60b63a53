module;
#include <vector>
export module mimic.envs.point_maze:planner;
import :maze;

export namespace mimic::envs::point_maze {

/// The Gymnasium-Robotics / Minari cell planner (minari-dataset-generation-scripts
/// maze_solver.QIteration): Q-iteration over all cells with moves (0,+1), (0,−1), (−1,0), (+1,0)
/// in that order (ties go to the lowest), R = 1 for entering the goal, 50 sweeps, discount 0.99.
class QIterationPlanner {
 public:
  /// A planner for `maze` (allocates its tables once).
  explicit QIterationPlanner(const MazeMap& maze);

  /// Fills `next` ((rows x cols), row-major) with the greedy path's successor of every cell on
  /// the path from `start` to `goal` and −1 elsewhere; returns false if the goal is not reached
  /// within rows·cols moves. As in the original, start == goal gives a detour: out to the best
  /// neighbour and back. No allocation after construction.
  bool plan(Cell start, Cell goal, std::vector<int>& next);

  /// The cells of the greedy path from `start` to `goal`, both included (tests, reports).
  std::vector<Cell> path(Cell start, Cell goal);

  /// Index of cell `c` in the (rows x cols) tables.
  [[nodiscard]] int index(Cell c) const { return c.row * cols_ + c.col; }

 private:
  int rows_ = 0;
  int cols_ = 0;
  std::vector<int> target_;   // (cells x 4) successor cell of each move, −1 when the move is invalid
  std::vector<int> landing_;  // (cells x 4) the cell a move points at, valid or not (for R)
  std::vector<double> q_;     // (cells x 4)
  std::vector<double> v_;     // (cells)
};

}  // namespace mimic::envs::point_maze
