#include "hrc/ml/report.hpp"

#include <cstdio>
#include <fstream>
#include <sstream>
#include <stdexcept>

namespace hrc::ml {

namespace {
nlohmann::json stats_json(const RunningStats& s) {
  return {{"n", s.count}, {"mean", s.mean()}, {"std", s.stddev()}};
}
}  // namespace

nlohmann::json to_json(const ClassificationReport& r) {
  nlohmann::json per = nlohmann::json::array();
  for (const auto& m : r.per_class) {
    per.push_back({{"name", m.name}, {"support", m.support}, {"tp", m.tp}, {"fp", m.fp},
                   {"fn", m.fn}, {"precision", m.precision}, {"recall", m.recall}, {"f1", m.f1},
                   {"confidence", {{"tp", stats_json(m.conf_tp)}, {"fp", stats_json(m.conf_fp)},
                                   {"fn", stats_json(m.conf_fn)}}}});
  }
  return {{"classes", r.classes},
          {"confusion", r.confusion},
          {"total", r.total},
          {"accuracy", r.accuracy},
          {"mean_tp_rate", r.mean_tp_rate},
          {"macro", {{"precision", r.macro_precision}, {"recall", r.macro_recall}, {"f1", r.macro_f1}}},
          {"per_class", per}};
}

void write_json(const std::filesystem::path& file, const nlohmann::json& j) {
  std::ofstream out(file);
  if (!out) throw std::runtime_error("cannot write JSON file '" + file.string() + "'");
  out << j.dump(2) << '\n';
}

nlohmann::json read_json(const std::filesystem::path& file) {
  std::ifstream in(file);
  if (!in) throw std::runtime_error("cannot open JSON file '" + file.string() + "'");
  try {
    return nlohmann::json::parse(in);
  } catch (const nlohmann::json::exception& e) {
    throw std::runtime_error("invalid JSON in '" + file.string() + "': " + e.what());
  }
}

std::string to_text(const ClassificationReport& r) {
  std::ostringstream os;
  char buf[256];
  std::snprintf(buf, sizeof buf, "samples %zu  accuracy %.4f  mean TP rate %.4f  macro P/R/F1 %.4f/%.4f/%.4f\n",
                r.total, r.accuracy, r.mean_tp_rate, r.macro_precision, r.macro_recall, r.macro_f1);
  os << buf;
  os << "class          support  precision  recall  f1      confTP  confFP  confFN\n";
  for (const auto& m : r.per_class) {
    std::snprintf(buf, sizeof buf, "%-14s %7zu  %9.4f  %6.4f  %6.4f  %6.3f  %6.3f  %6.3f\n",
                  m.name.c_str(), m.support, m.precision, m.recall, m.f1, m.conf_tp.mean(),
                  m.conf_fp.mean(), m.conf_fn.mean());
    os << buf;
  }
  os << "confusion [truth x prediction]:\n";
  for (std::size_t i = 0; i < r.classes.size(); ++i) {
    std::snprintf(buf, sizeof buf, "%-14s", r.classes[i].c_str());
    os << buf;
    for (auto c : r.confusion[i]) { std::snprintf(buf, sizeof buf, " %6zu", c); os << buf; }
    os << '\n';
  }
  return os.str();
}

}  // namespace hrc::ml
