module;
#include <vector>
module mimic.envs.point_maze;
import mimic.core;

namespace mimic::envs::point_maze {

namespace {
constexpr int kMoves[4][2] = {{0, 1}, {0, -1}, {-1, 0}, {1, 0}};  // Δ(row, col), the script's order
constexpr int kSweeps = 50;
constexpr double kDiscount = 0.99;
}  // namespace

QIterationPlanner::QIterationPlanner(const MazeMap& maze) : rows_(maze.rows()), cols_(maze.cols()) {
  const int n = rows_ * cols_;
  target_.assign(static_cast<std::size_t>(n) * 4, -1);
  landing_.assign(static_cast<std::size_t>(n) * 4, -1);
  q_.assign(static_cast<std::size_t>(n) * 4, 0.0);
  v_.assign(static_cast<std::size_t>(n), 0.0);
  for (int i = 0; i < rows_; ++i) {
    for (int j = 0; j < cols_; ++j) {
      for (int a = 0; a < 4; ++a) {
        const Cell c{i + kMoves[a][0], j + kMoves[a][1]};
        const bool inside = c.row >= 0 && c.row < rows_ && c.col >= 0 && c.col < cols_;
        const int k = (i * cols_ + j) * 4 + a;
        landing_[k] = inside ? index(c) : -1;
        // Invalid moves (walls, outside) have an all-zero transition row, not a self-loop.
        target_[k] = inside && !maze.is_wall(c) ? index(c) : -1;
      }
    }
  }
}

bool QIterationPlanner::plan(Cell start, Cell goal, std::vector<int>& next) {
  const int n = rows_ * cols_;
  core::check(start.row >= 0 && start.row < rows_ && start.col >= 0 && start.col < cols_,
              "plan: start outside the map");
  core::check(goal.row >= 0 && goal.row < rows_ && goal.col >= 0 && goal.col < cols_, "plan: goal outside the map");
  core::check(static_cast<int>(next.size()) == n, "plan: next must be (rows x cols)");
  const int g = index(goal);
  for (double& q : q_) q = 0.0;
  for (int sweep = 0; sweep < kSweeps; ++sweep) {
    for (int s = 0; s < n; ++s) {
      double m = q_[s * 4];
      for (int a = 1; a < 4; ++a) m = q_[s * 4 + a] > m ? q_[s * 4 + a] : m;
      v_[s] = m;
    }
    // Q = R + γ·T·V with T one-hot (or all zero): the products are exact, so this is bitwise the
    // NumPy expression for the same values.
    for (int k = 0; k < n * 4; ++k) {
      const double r = landing_[k] == g ? 1.0 : 0.0;
      q_[k] = r + kDiscount * (target_[k] >= 0 ? v_[target_[k]] : 0.0);
    }
  }
  for (int& c : next) c = -1;
  int s = index(start);
  for (int moves = 0; moves < n; ++moves) {
    int best = 0;
    for (int a = 1; a < 4; ++a) best = q_[s * 4 + a] > q_[s * 4 + best] ? a : best;  // first maximum wins
    // An invalid best move would leave the cell in place (the script's "next state" of a wall
    // move is the wall cell, which never has a path on); treat it as failure.
    const int ns = target_[s * 4 + best];
    if (ns < 0) return false;
    next[s] = ns;
    if (ns == g) return true;
    s = ns;
  }
  return false;
}

std::vector<Cell> QIterationPlanner::path(Cell start, Cell goal) {
  std::vector<int> next(static_cast<std::size_t>(rows_) * cols_, -1);
  std::vector<Cell> out{start};
  if (!plan(start, goal, next)) return out;
  int s = index(start);
  const int g = index(goal);
  // Follow the successor map; with start == goal the first step leaves the goal.
  for (int moves = 0; moves < rows_ * cols_; ++moves) {
    s = next[s];
    out.push_back(Cell{s / cols_, s % cols_});
    if (s == g) break;
  }
  return out;
}

}  // namespace mimic::envs::point_maze
