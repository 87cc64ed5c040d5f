#include <pointjet/errors.hpp>
#include <pointjet/params.hpp>

#include <string>

namespace pointjet {

const char* to_string(Profile p) { return p == Profile::Paper ? "paper" : "robust"; }

Profile profile_from_string(const char* s) {
  const std::string v = s ? s : "";
  if (v == "paper") return Profile::Paper;
  if (v == "robust") return Profile::Robust;
  throw InputError("unknown profile '" + v + "' (expected paper or robust)");
}

}  // namespace pointjet
