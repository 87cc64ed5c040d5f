// Per-point scale (§3, "Scale"): the base neighbourhood N_k(i) inside wider rows.
#include <pointjet/errors.hpp>
#include <pointjet/neighbors.hpp>

#include <string>

namespace pointjet {

void set_base_neighborhood(NeighborTable& table, const Points& points, int base_k) {
  if (base_k < 3 || base_k > table.k)
    throw InputError("base neighbourhood of " + std::to_string(base_k) + " points for rows of " +
                     std::to_string(table.k));
  if (points.size() != table.n || table.index.size() != table.n * std::size_t(table.k))
    throw InputError("set_base_neighborhood: the table does not match the points");
  table.base_k = base_k;
  table.jet_wide.clear();
  table.radius.resize(table.n);
  // Rows are sorted by distance, so entry base_k - 1 is the farthest of N_k(i).
  for (std::size_t i = 0; i < table.n; ++i) {
    const Index* row = table.row(i);
    table.radius[i] = float((points[std::size_t(row[base_k - 1])] - points[i]).norm());
  }
}

}  // namespace pointjet
