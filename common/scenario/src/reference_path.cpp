#include "skein/scenario/reference_path.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

#include "skein/model/reference.hpp"

namespace skein {

std::vector<Position> referencePolyline(const Scenario& base) {
  ReferenceTrajectory ref(base.reference);
  std::vector<Position> pts;
  const ReferencePoint start = ref.at(0.0);
  const Position h0(std::sin(start.heading_rad), std::cos(start.heading_rad));
  pts.push_back(Position(start.x_m, start.y_m) - 1e6 * h0);
  const int n = std::max(1, static_cast<int>(std::ceil(base.duration_s)));
  for (int i = 0; i <= n; ++i) {
    const ReferencePoint p = ref.at(base.duration_s * i / n);
    pts.emplace_back(p.x_m, p.y_m);
  }
  return pts;
}

Position nearestOnPolyline(const std::vector<Position>& pts, const Position& c, Position* tangent) {
  Position best = pts.front();
  double best_d2 = std::numeric_limits<double>::infinity();
  for (std::size_t i = 0; i + 1 < pts.size(); ++i) {
    const Position a = pts[i], ab = pts[i + 1] - pts[i];
    const double len2 = ab.squaredNorm();
    const double t = len2 > 0 ? std::clamp((c - a).dot(ab) / len2, 0.0, 1.0) : 0.0;
    const Position q = a + t * ab;
    const double d2 = (c - q).squaredNorm();
    if (d2 < best_d2) {
      best_d2 = d2;
      best = q;
      if (tangent && len2 > 0) *tangent = ab / std::sqrt(len2);
    }
  }
  return best;
}

double distanceToPolyline(const std::vector<Position>& pts, const Position& c) {
  return (c - nearestOnPolyline(pts, c)).norm();
}

}  // namespace skein
