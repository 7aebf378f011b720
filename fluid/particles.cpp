#include "fluid/particles.hpp"

#include <algorithm>
#include <cmath>

#include "common/error.hpp"

namespace fsi::fluid {

namespace {
template <class T>
void permute(std::vector<T>& a, const std::vector<int>& order, std::vector<T>& tmp) {
  const std::size_t m = order.size();
  tmp.resize(m);
  for (std::size_t k = 0; k < m; ++k) tmp[k] = a[static_cast<std::size_t>(order[k])];
  std::copy(tmp.begin(), tmp.end(), a.begin());
}
}  // namespace

void Particles::permute_leading(const std::vector<int>& order) {
  FSI_CHECK(order.size() <= x.size(), "permute_leading: " << order.size() << " slots of " << x.size());
  std::vector<Vec2> tv;
  std::vector<double> td;
  std::vector<int> ti;
  std::vector<Kind> tk;
  std::vector<std::uint8_t> tu;
  permute(x, order, tv);
  permute(v, order, tv);
  permute(x_ref, order, tv);
  permute(normal, order, tv);
  permute(d_ext, order, tv);
  permute(v_ext, order, tv);
  permute(p, order, td);
  permute(n, order, td);
  permute(length, order, td);
  permute(layer, order, ti);
  permute(parent, order, ti);
  permute(body, order, ti);
  permute(id, order, ti);
  permute(kind, order, tk);
  permute(surface, order, tu);
}

std::vector<int> cell_order(const std::vector<Vec2>& x, int count, double cell) {
  FSI_CHECK(cell > 0.0 && count >= 0 && static_cast<std::size_t>(count) <= x.size(), "cell_order: bad arguments");
  std::vector<int> order(static_cast<std::size_t>(count));
  if (count == 0) return order;
  Vec2 lo = x[0], hi = x[0];
  for (const Vec2& p : x) {
    lo = lo.cwiseMin(p);
    hi = hi.cwiseMax(p);
  }
  const long nx = static_cast<long>((hi.x() - lo.x()) / cell) + 1;
  const long ny = static_cast<long>((hi.y() - lo.y()) / cell) + 1;
  FSI_CHECK(nx * ny < 200'000'000L, "cell_order: grid too large (" << nx << " x " << ny << " cells)");
  std::vector<int> of(static_cast<std::size_t>(count)), start(static_cast<std::size_t>(nx * ny) + 1, 0);
  for (int i = 0; i < count; ++i) {
    const Vec2& p = x[static_cast<std::size_t>(i)];
    const long cx = std::min(nx - 1, static_cast<long>((p.x() - lo.x()) / cell));
    const long cy = std::min(ny - 1, static_cast<long>((p.y() - lo.y()) / cell));
    of[static_cast<std::size_t>(i)] = static_cast<int>(cy * nx + cx);
    ++start[static_cast<std::size_t>(of[static_cast<std::size_t>(i)]) + 1];
  }
  for (std::size_t c = 1; c < start.size(); ++c) start[c] += start[c - 1];
  for (int i = 0; i < count; ++i) order[static_cast<std::size_t>(start[static_cast<std::size_t>(of[static_cast<std::size_t>(i)])]++)] = i;
  return order;
}

}  // namespace fsi::fluid
