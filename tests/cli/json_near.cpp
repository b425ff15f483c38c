// Checks numbers of a JSON object against numbers of another (the truth),
// for the CLI tests: beeline_json_near RESULT.json TRUTH.json CHECK...
// where CHECK is FIELD=TRUTH.PATH~TOLERANCE (the result's top-level FIELD
// within TOLERANCE of the truth's dotted PATH) or FIELD=TRUTH.PATH~TOLERANCE%
// (relative). Exit 0 when every check holds, 1 when one fails, 2 on bad use.
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <string>

#include <nlohmann/json.hpp>

namespace {

bool load(const char* path, nlohmann::json& out) {
  std::ifstream f(path);
  if (!f) return false;
  out = nlohmann::json::parse(f, nullptr, false);
  return !out.is_discarded();
}

const nlohmann::json* at_path(const nlohmann::json& j, const std::string& path) {
  const nlohmann::json* p = &j;
  std::size_t start = 0;
  while (start <= path.size()) {
    const std::size_t dot = path.find('.', start);
    const std::string key = path.substr(start, dot == std::string::npos ? std::string::npos : dot - start);
    if (!p->is_object() || !p->contains(key)) return nullptr;
    p = &(*p)[key];
    if (dot == std::string::npos) break;
    start = dot + 1;
  }
  return p;
}

}  // namespace

int main(int argc, char** argv) {
  if (argc < 4) {
    std::fprintf(stderr, "usage: %s RESULT.json TRUTH.json FIELD=TRUTH.PATH~TOL[%%]...\n", argv[0]);
    return 2;
  }
  nlohmann::json result, truth;
  if (!load(argv[1], result)) return std::fprintf(stderr, "%s: not a JSON file\n", argv[1]), 2;
  if (!load(argv[2], truth)) return std::fprintf(stderr, "%s: not a JSON file\n", argv[2]), 2;
  int failed = 0;
  for (int i = 3; i < argc; ++i) {
    const std::string c = argv[i];
    const std::size_t eq = c.find('='), tilde = c.find('~');
    if (eq == std::string::npos || tilde == std::string::npos || tilde < eq)
      return std::fprintf(stderr, "bad check '%s'\n", argv[i]), 2;
    const std::string field = c.substr(0, eq), path = c.substr(eq + 1, tilde - eq - 1);
    std::string tol_text = c.substr(tilde + 1);
    const bool relative = !tol_text.empty() && tol_text.back() == '%';
    if (relative) tol_text.pop_back();
    char* end = nullptr;
    const double tol = std::strtod(tol_text.c_str(), &end);
    if (end == tol_text.c_str() || *end != '\0' || !(tol >= 0.0)) return std::fprintf(stderr, "bad tolerance in '%s'\n", argv[i]), 2;
    const nlohmann::json* r = at_path(result, field);
    const nlohmann::json* t = at_path(truth, path);
    if (r == nullptr || !r->is_number()) { std::printf("FAIL %s: no number in the result\n", field.c_str()); ++failed; continue; }
    if (t == nullptr || !t->is_number()) return std::fprintf(stderr, "%s: no number at %s\n", argv[2], path.c_str()), 2;
    const double rv = r->get<double>(), tv = t->get<double>();
    const double limit = relative ? tol / 100.0 * std::fabs(tv) : tol;
    const bool ok = std::fabs(rv - tv) <= limit;
    std::printf("%s %s = %.6g, truth %s = %.6g, |difference| %.4g, limit %.4g\n", ok ? "ok  " : "FAIL", field.c_str(), rv,
                path.c_str(), tv, std::fabs(rv - tv), limit);
    failed += ok ? 0 : 1;
  }
  return failed == 0 ? 0 : 1;
}
