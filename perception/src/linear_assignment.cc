#include "silbench/perception/linear_assignment.h"

#include <limits>
#include <stdexcept>

namespace silbench::perception {

// Hungarian method with row/column potentials (shortest augmenting paths), 1-based internally.
std::vector<int> HungarianSquare(const std::vector<std::vector<double>>& a) {
  const int n = static_cast<int>(a.size());
  for (const auto& row : a) {
    if (static_cast<int>(row.size()) != n) throw std::invalid_argument("matrix is not square");
  }
  constexpr double kInf = std::numeric_limits<double>::infinity();
  std::vector<double> u(n + 1, 0.0), v(n + 1, 0.0), minv(n + 1);
  std::vector<int> p(n + 1, 0), way(n + 1, 0);
  std::vector<char> used(n + 1);
  for (int i = 1; i <= n; ++i) {
    p[0] = i;
    int j0 = 0;
    std::fill(minv.begin(), minv.end(), kInf);
    std::fill(used.begin(), used.end(), 0);
    do {
      used[j0] = 1;
      const int i0 = p[j0];
      double delta = kInf;
      int j1 = 0;
      for (int j = 1; j <= n; ++j) {
        if (used[j]) continue;
        const double cur = a[i0 - 1][j - 1] - u[i0] - v[j];
        if (cur < minv[j]) {
          minv[j] = cur;
          way[j] = j0;
        }
        if (minv[j] < delta) {
          delta = minv[j];
          j1 = j;
        }
      }
      for (int j = 0; j <= n; ++j) {
        if (used[j]) {
          u[p[j]] += delta;
          v[j] -= delta;
        } else {
          minv[j] -= delta;
        }
      }
      j0 = j1;
    } while (p[j0] != 0);
    do {
      const int j1 = way[j0];
      p[j0] = p[j1];
      j0 = j1;
    } while (j0 != 0);
  }
  std::vector<int> col_of_row(n, -1);
  for (int j = 1; j <= n; ++j) {
    if (p[j] != 0) col_of_row[p[j] - 1] = j - 1;
  }
  return col_of_row;
}

Assignment SolveAssignment(const std::vector<std::vector<double>>& cost, int cols,
                           double cost_limit) {
  const int rows = static_cast<int>(cost.size());
  if (cols < 0) throw std::invalid_argument("negative column count");
  Assignment out;
  if (rows == 0 || cols == 0) {
    for (int r = 0; r < rows; ++r) out.unmatched_rows.push_back(r);
    for (int c = 0; c < cols; ++c) out.unmatched_cols.push_back(c);
    return out;
  }
  // [ C      L/2 ]   C clipped above at L (never chosen over two dummies),
  // [ L/2    0   ]   L/2: leaving a row or a column unmatched.
  const int n = rows + cols;
  const double half = 0.5 * cost_limit;
  std::vector<std::vector<double>> ext(n, std::vector<double>(n, 0.0));
  for (int r = 0; r < n; ++r) {
    for (int c = 0; c < n; ++c) {
      if (r < rows && c < cols) {
        if (static_cast<int>(cost[r].size()) != cols)
          throw std::invalid_argument("ragged cost matrix");
        ext[r][c] = std::min(cost[r][c], cost_limit + 1.0);
      } else if (r < rows || c < cols) {
        ext[r][c] = half;
      }
    }
  }
  const std::vector<int> col = HungarianSquare(ext);
  std::vector<char> col_used(cols, 0);
  for (int r = 0; r < rows; ++r) {
    const int c = col[r];
    if (c < cols && cost[r][c] <= cost_limit) {
      out.matches.emplace_back(r, c);
      col_used[c] = 1;
    } else {
      out.unmatched_rows.push_back(r);
    }
  }
  for (int c = 0; c < cols; ++c) {
    if (!col_used[c]) out.unmatched_cols.push_back(c);
  }
  return out;
}

}  // namespace silbench::perception
