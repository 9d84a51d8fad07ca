// Exact rectangular linear assignment with a cost limit, as ByteTrack uses it (lapjv with
// extend_cost and cost_limit): a row and a column are matched only when that lowers the total of
// matched costs plus cost_limit / 2 for every unmatched row and column, i.e. never at a cost above
// the limit. Solved exactly with the Hungarian method (O(n^3)) on the extended square matrix.
#pragma once

#include <utility>
#include <vector>

namespace silbench::perception {

struct Assignment {
  std::vector<std::pair<int, int>> matches;  // (row, column), ascending row
  std::vector<int> unmatched_rows;           // ascending
  std::vector<int> unmatched_cols;           // ascending
};

// cost[r][c] for rows x cols (every row has `cols` entries); rows or cols may be 0 (so the
// column count is passed explicitly).
// Throws std::invalid_argument for cols < 0 or a row whose size is not cols.
Assignment SolveAssignment(const std::vector<std::vector<double>>& cost, int cols,
                           double cost_limit);

// Minimum-cost perfect assignment of a square matrix; returns the column of each row.
// Throws std::invalid_argument when a row's size is not the row count.
std::vector<int> HungarianSquare(const std::vector<std::vector<double>>& cost);

}  // namespace silbench::perception
