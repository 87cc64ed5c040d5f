// Progress reporting and cancellation, in the style of CGAL's `callback` parameter.
#pragma once
#include <functional>
#include <string_view>

namespace pointjet {

// Called now and then during long work with the current stage ("knn", "jets",
// "normals", ...) and the fraction of that stage done, in [0, 1]. Return false to cancel:
// the running call then throws pointjet::Cancelled promptly and leaves its input as it was.
// May be called from any thread, but never from two threads at once.
using ProgressCallback = std::function<bool(std::string_view stage, double fraction)>;

}  // namespace pointjet
