#include "tools/msrc12_fold.hpp"

#include <chrono>
#include <cmath>
#include <functional>
#include <iostream>
#include <algorithm>
#include <map>
#include <memory>
#include <set>
#include <string>
#include <utility>

#include "core/msrc12_library.hpp"
#include "tools/memo_feature_map.hpp"
#include "tools/msrc12_report.hpp"

namespace hrc::collaboration::cli {

namespace {

using Pair = std::pair<const Msrc12Sequence*, const Msrc12Sequence*>;

std::vector<Msrc12PairResult> run(const std::vector<Pair>& pairs, const Msrc12Protocol& p, bool verbose) {
  std::vector<Msrc12PairResult> out;
  for (std::size_t i = 0; i < pairs.size(); ++i) {
    auto r = pairs[i].first == pairs[i].second ? evaluate_msrc12_within(*pairs[i].first, p)
                                               : evaluate_msrc12_pair(*pairs[i].first, *pairs[i].second, p);
    if (r) out.push_back(std::move(*r));
    if (verbose && (i % 20 == 0 || i + 1 == pairs.size())) std::cerr << "\rpairs " << (i + 1) << "/" << pairs.size() << std::flush;
  }
  if (verbose) std::cerr << "\n";
  return out;
}

/// The authored repetitions of the sequences that `keep` accepts (all without it), in positions:
/// the libraries serve the positions detector (with --embed only --fusion allows them).
Result<std::shared_ptr<const Msrc12Library>> positions_library(const std::vector<Msrc12Sequence>& seqs,
                                                               const Msrc12Protocol& proto,
                                                               const std::function<bool(const Msrc12Sequence&)>& keep) {
  Msrc12Protocol positions = proto;
  positions.trigger_map.reset();
  positions.trigger_map_by_person.clear();
  positions.trigger_map_by_sequence.clear();
  std::vector<const Msrc12Sequence*> chosen;
  for (const auto& q : seqs)
    if (!keep || keep(q)) chosen.push_back(&q);
  auto lib = build_msrc12_library(chosen, positions);
  if (!lib) return lib.error();
  return std::make_shared<const Msrc12Library>(std::move(*lib));
}

/// The spurious firings on motion that holds none of the gesture (--other-gestures): the detector
/// of each test pair's author sequence, authored as in the protocol, runs over every sequence of the
/// same person that shows another gesture (its action points removed, so every firing is spurious).
nlohmann::json other_gestures(const std::vector<Msrc12Sequence>& seqs, const std::vector<Pair>& test,
                              const Msrc12Protocol& p, bool within) {
  std::map<int, std::pair<std::size_t, double>> by_gesture;  // firings, minutes
  std::size_t pairs = 0, firings = 0;
  double minutes = 0.0;
  std::vector<std::pair<double, std::string>> worst;  // firings per minute, "author -> act"
  std::vector<double> off_plane;  // of each spurious firing, with the out-of-plane gate on
  nlohmann::json by_author = nlohmann::json::array();
  std::vector<const Msrc12Sequence*> authors;  // each test pair's author sequence, once
  for (const auto& [author, act] : test)
    if (std::find(authors.begin(), authors.end(), author) == authors.end()) authors.push_back(author);
  for (std::size_t i = 0; i < authors.size(); ++i) {
    const auto& author = *authors[i];
    for (const auto& other : seqs) {
      if (other.person != author.person || other.gesture == author.gesture) continue;
      Msrc12Sequence act{other.id, other.gesture, other.person, other.clip, {}};
      auto r = evaluate_msrc12_pair(within ? msrc12_authored_part(author, p, true) : author, act, p);
      if (!r) continue;  // too few action points to author from
      const double min = other.clip.duration() / 60.0;
      ++pairs;
      firings += r->false_detections;
      minutes += min;
      by_gesture[author.gesture].first += r->false_detections;
      by_gesture[author.gesture].second += min;
      if (r->false_detections) worst.emplace_back(r->false_detections / min, author.id + " -> " + other.id);
      for (double f : r->detection_off_plane) off_plane.push_back(f);
      if (!r->detection_off_plane.empty())
        by_author.push_back({{"author", author.id}, {"act", other.id}, {"plane_reference", r->plane_reference},
                             {"off_plane", r->detection_off_plane}});
    }
    if (i % 20 == 0 || i + 1 == authors.size()) std::cerr << "\rother gestures: " << (i + 1) << "/" << authors.size() << std::flush;
  }
  std::cerr << "\n";
  std::sort(worst.rbegin(), worst.rend());
  nlohmann::json per = nlohmann::json::object(), top = nlohmann::json::array();
  for (const auto& [g, fm] : by_gesture)
    per["G" + std::to_string(g)] = {{"firings", fm.first}, {"minutes", fm.second},
                                    {"per_minute", fm.second > 0 ? fm.first / fm.second : 0.0}};
  for (std::size_t k = 0; k < worst.size() && k < 10; ++k) top.push_back({{"pair", worst[k].second}, {"per_minute", worst[k].first}});
  return {{"definition", "each held-out sequence's detector over the same person's sequences of the other gestures; every firing is spurious"},
          {"pairs", pairs}, {"minutes", minutes}, {"firings", firings},
          {"per_minute", minutes > 0 ? firings / minutes : 0.0}, {"per_gesture", per}, {"worst_pairs", top},
          {"off_plane", off_plane}, {"off_plane_pairs", by_author}};
}

/// Body-centred clips of the given persons' sequences, as embedding data (clips owns the clips).
std::vector<EmbeddingSequence> embedding_data(const std::vector<Msrc12Sequence>& seqs, const std::set<std::string>& persons,
                                              const Msrc12Protocol& proto, std::vector<MotionClip>& clips) {
  std::vector<const Msrc12Sequence*> used;
  for (const auto& s : seqs)
    if (persons.count(s.person)) used.push_back(&s);
  clips.clear();
  clips.reserve(used.size());
  std::vector<EmbeddingSequence> data;
  for (const auto* s : used) {
    clips.push_back(proto.centre_tau_s > 0.0 ? body_centred(s->clip, proto.centre_tau_s) : s->clip);
    data.push_back({&clips.back(), s->action_points, s->gesture, s->person});
  }
  return data;
}

/// A trained embedding and the data it was trained on (the replay data of its adaptations).
struct TrainedEmbedding {
  std::shared_ptr<MotionEmbedding> model;
  std::vector<MotionClip> clips;
  std::vector<EmbeddingSequence> data;  // points into clips
};

/// Trains the learned trigger representation on the given persons' body-centred sequences; logs
/// its loss (no augmentation) on them and on the held-out persons (a diagnostic, chooses nothing).
Status train_embedding(const std::vector<Msrc12Sequence>& seqs, const std::set<std::string>& persons,
                       const std::set<std::string>& held_out, const Msrc12Protocol& proto, const EmbeddingConfig& cfg,
                       TrainedEmbedding& out, nlohmann::json& log) {
  std::vector<MotionClip> held_clips;
  out.data = embedding_data(seqs, persons, proto, out.clips);
  const auto t0 = std::chrono::steady_clock::now();
  auto m = MotionEmbedding::train(out.data, cfg, [&](int e, int n, double loss) {
    std::cerr << "\rembedding (" << persons.size() << " persons): epoch " << e << "/" << n << ", loss " << loss << std::flush;
  });
  std::cerr << "\n";
  if (!m) return m.error();
  out.model = *m;
  const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  const auto own = out.model->loss(out.data);
  const auto other = out.model->loss(embedding_data(seqs, held_out, proto, held_clips));
  const auto& l = out.model->log();
  log = {{"persons", std::vector<std::string>(persons.begin(), persons.end())},
         {"window_frames", cfg.window}, {"hidden", cfg.hidden}, {"epochs", cfg.epochs}, {"batches", cfg.batches},
         {"batch", cfg.batch}, {"lr", cfg.lr}, {"margin", cfg.margin}, {"seed", cfg.seed}, {"max_interval_s", cfg.max_interval_s},
         {"augment", {{"scale", cfg.aug_scale}, {"rotate_deg", cfg.aug_rotate_deg}, {"offset_m", cfg.aug_offset_m}}},
         {"sequences", l.sequences}, {"gestures", l.gestures}, {"labelled_frames", l.labelled_frames},
         {"epoch_loss", l.epoch_loss}, {"train_seconds", seconds},
         {"loss_own_persons", own ? nlohmann::json(*own) : nlohmann::json(nullptr)},
         {"loss_held_out_persons", other ? nlohmann::json(*other) : nlohmann::json(nullptr)}};
  if (own && other) std::cerr << "embedding loss (no augmentation): own persons " << *own << ", held out " << *other << "\n";
  return {};
}

/// The fold's embeddings: one on all train persons (for the test persons) and, cross-fitted, one
/// per half of the train persons, used for the persons of the other half, so that tuning and the
/// train figures never see a representation fitted to the person's own motion. With adapt, each
/// authoring sequence also gets its adapted copy of its person's embedding.
Status train_embeddings(const std::vector<Msrc12Sequence>& seqs, const std::set<std::string>& train_persons,
                        const std::set<std::string>& test_persons, const EmbeddingConfig& cfg,
                        const std::optional<EmbeddingAdaptConfig>& adapt, bool within, Msrc12Protocol& proto,
                        nlohmann::json& log) {
  std::set<std::string> half[2];
  std::size_t i = 0;
  for (const auto& p : train_persons) half[i++ % 2].insert(p);
  nlohmann::json all_log, half_log[2];
  TrainedEmbedding trained[3];  // all train persons, half 0, half 1
  if (auto st = train_embedding(seqs, train_persons, test_persons, proto, cfg, trained[0], all_log); !st) return st;
  proto.trigger_map = std::make_shared<MemoFeatureMap>(trained[0].model);
  for (int h = 0; h < 2; ++h) {
    if (auto st = train_embedding(seqs, half[h], half[1 - h], proto, cfg, trained[1 + h], half_log[h]); !st) return st;
    auto memo = std::make_shared<MemoFeatureMap>(trained[1 + h].model);
    for (const auto& p : half[1 - h]) proto.trigger_map_by_person[p] = memo;
  }
  log = {{"test_persons", all_log}, {"cross_fitted", {half_log[0], half_log[1]}}};
  if (!adapt) return {};
  const auto base_of = [&](const std::string& person) -> const TrainedEmbedding& {
    if (half[1].count(person)) return trained[1];  // half 1 is scored with the model of half 0
    if (half[0].count(person)) return trained[2];
    return trained[0];
  };
  const auto t0 = std::chrono::steady_clock::now();
  std::size_t done = 0, skipped = 0, n = 0;
  std::vector<double> losses;
  for (const auto& s : seqs) {
    if (!train_persons.count(s.person) && !test_persons.count(s.person)) continue;
    ++n;
    const TrainedEmbedding& base = base_of(s.person);
    Msrc12Sequence part = msrc12_authored_part(s, proto, within);
    if (proto.centre_tau_s > 0.0) part.clip = body_centred(part.clip, proto.centre_tau_s);
    const auto& ap = part.action_points;  // a labelled cycle: the embedding's own rule
    bool cycle = false;
    for (std::size_t j = 0; j + 1 < ap.size(); ++j)
      cycle = cycle || (ap[j + 1] - ap[j] > 0.2 && ap[j + 1] - ap[j] <= cfg.max_interval_s);
    if (!cycle) { ++skipped; continue; }
    EmbeddingAdaptConfig c = *adapt;
    c.seed = adapt->seed + n;
    auto m = base.model->adapted({&part.clip, part.action_points, part.gesture, part.person}, base.data, c);
    if (!m) return make_error(m.error().code, s.id + ": " + m.error().message);
    losses.push_back((*m)->log().epoch_loss.back());
    proto.trigger_map_by_sequence[s.id] = std::make_shared<MemoFeatureMap>(*m);
    ++done;
    if (done % 20 == 0) std::cerr << "\rembedding adapted to " << done << " sequences (" << skipped << " without a labelled cycle)" << std::flush;
  }
  const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  std::cerr << "\rembedding adapted to " << done << " sequences (" << skipped << " without a labelled cycle), " << seconds << " s\n";
  log["adapted"] = {{"batches", adapt->batches}, {"lr", adapt->lr}, {"user_share", adapt->user_share},
                    {"sequences", done}, {"without_labelled_cycle", skipped}, {"seconds", seconds},
                    {"adaptation_loss", losses}};
  return {};
}

}  // namespace

Result<FoldRun> evaluate_fold(const Args& a, const std::filesystem::path& dir, const std::vector<Msrc12Sequence>& seqs,
                              Msrc12Protocol proto, std::size_t train_parity, double max_pairs,
                              const std::optional<EmbeddingConfig>& embed,
                              const std::optional<EmbeddingAdaptConfig>& adapt) {
  // Teaching from a miss is the user's reaction while acting: the parameters are tuned without it,
  // and the final train and test runs use it.
  const bool teach = proto.teach_misses;
  proto.teach_misses = false;
  const double rival_ratio = proto.rival_ratio;  // competing gestures: also the user's reaction-free final runs only
  proto.rival_ratio = 0.0;
  std::map<std::pair<std::string, int>, std::vector<const Msrc12Sequence*>> by;
  std::set<std::string> persons;
  for (const auto& s : seqs) { by[{s.person, s.gesture}].push_back(&s); persons.insert(s.person); }
  std::set<std::string> train_persons;
  std::size_t idx = 0;
  for (const auto& p : persons) if (idx++ % 2 == train_parity) train_persons.insert(p);
  std::vector<Pair> train, test;
  const bool within = a.has("--within");
  for (const auto& [key, v] : by)
    for (auto* x : v)
      for (auto* y : v)
        if (within ? x == y : x != y) (train_persons.count(key.first) ? train : test).emplace_back(x, y);
  nlohmann::json embed_log;
  if (embed) {  // learned trigger representation, from the training persons only
    std::set<std::string> test_persons;
    for (const auto& p : persons)
      if (!train_persons.count(p)) test_persons.insert(p);
    if (auto st = train_embeddings(seqs, train_persons, test_persons, *embed, adapt, within, proto, embed_log); !st)
      return st.error();
  }
  if (proto.library_templates > 0 || proto.plane_prior_weight > 0.0 || a.has("--tune-library")) {  // from the training persons only
    auto lib = positions_library(seqs, proto, [&](const Msrc12Sequence& q) { return train_persons.count(q.person) > 0; });
    if (!lib) return lib.error();
    std::cerr << "gesture library: " << (*lib)->entries.size() << " repetitions of " << train_persons.size() << " train persons\n";
    proto.library = *lib;
  }
  if (proto.own_templates > 0 || a.has("--tune-own")) {  // every person's authored repetitions
    auto lib = positions_library(seqs, proto, {});
    if (!lib) return lib.error();
    std::cerr << "the users' other sessions: " << (*lib)->entries.size() << " authored repetitions\n";
    proto.own_library = *lib;
  }
  const auto cap = static_cast<std::size_t>(max_pairs);
  if (train.size() > cap) train.resize(cap);
  if (test.size() > cap) test.resize(cap);
  nlohmann::json tuning = nlohmann::json::array();
  if (a.has("--tune")) {  // everything below sees the training persons only
    // Runs one candidate setting on the training pairs, records it in the report and logs it.
    const auto try_setting = [&](const Msrc12Protocol& p, nlohmann::json params) {
      const auto s = summarize_msrc(run(train, p, false), p.window_s);
      const double sc = score(s);
      std::cerr << "tune";
      for (const auto& [k, v] : params.items()) std::cerr << " " << k << "=" << v;
      std::cerr << " score=" << sc << " detected=" << s["triggers"]["detected_pct"] << " false=" << s["triggers"]["false_detections"]
                << " mean_ms=" << s["triggers"]["error_ms"]["mean"] << "\n";
      params["score"] = sc;
      params["detected_pct"] = s["triggers"]["detected_pct"];
      params["false_per_100"] = s["triggers"]["false_per_100_action_points"];
      params["mean_error_ms"] = s["triggers"]["error_ms"]["mean"];
      tuning.push_back(std::move(params));
      return sc;
    };
    double best = -1e9;
    Msrc12Protocol best_p = proto;
    const std::vector<double> a_grid = {0.5, 0.6, 0.7, 0.8, 0.9, 1.0, 1.2};
    // Slope constraint off (0) or at most 2x / 3x faster than a template; with it on, the
    // min-duration gate may be lower or off (0).
    // --tune-quick (exploration of costlier features): R = 2 only, min duration 0 / 0.6, confirm 0.15-0.3.
    const bool quick = a.has("--tune-quick");
    // --tune-tail: the end gate's limit (tail_factor) is tuned too, over 1 / 1.5 / 2.
    const std::vector<double> tail_grid = a.has("--tune-tail") ? std::vector<double>{1.0, 1.5, 2.0} : std::vector<double>{proto.trigger.tail_factor};
    for (double tf : tail_grid)
    for (int sp : quick ? std::vector<int>{2} : std::vector<int>{0, 2, 3})
    for (double md : quick ? std::vector<double>{0.0, 0.6} : sp == 0 ? std::vector<double>{0.4, 0.5, 0.6} : std::vector<double>{0.0, 0.4, 0.6})
      for (double av : a_grid)
        for (double cs : quick ? std::vector<double>{0.15, 0.2, 0.3} : std::vector<double>{0.1, 0.15, 0.2, 0.3}) {
          Msrc12Protocol p = proto;
          p.trigger.a = av; p.trigger.confirm_s = cs; p.trigger.min_duration_ratio = md; p.trigger.max_speedup = sp;
          p.trigger.tail_factor = tf;
          const double sc = try_setting(p, {{"a", av}, {"min_duration_ratio", md}, {"max_speedup", sp}, {"confirm_s", cs}, {"tail_factor", tf}});
          if (sc > best) { best = sc; best_p = p; }
        }
    proto = best_p;
    if (a.has("--per-gesture-a")) {  // per-gesture a at the chosen confirm / min duration
      // Down to 0.3: with the global grid's lower end (0.5), G1, G9 and G11 sat at the edge.
      std::map<double, std::vector<Msrc12PairResult>> by_a;
      std::vector<double> per_gesture_grid = {0.3, 0.4};
      per_gesture_grid.insert(per_gesture_grid.end(), a_grid.begin(), a_grid.end());
      for (double av : per_gesture_grid) {
        Msrc12Protocol p = proto;
        p.trigger.a = av;
        by_a[av] = run(train, p, false);
      }
      proto.a_per_gesture = choose_per_gesture_a(by_a);
    }
    // Grid search over named axes (the first one outermost) from the chosen setting, which stays
    // unless a grid point scores higher on train; `off` names the starting point in the tuning log.
    struct Axis {
      const char* key;
      std::vector<nlohmann::json> values;
      std::function<void(Msrc12Protocol&, const nlohmann::json&)> set;
    };
    const auto tune_grid = [&](const nlohmann::json& off, const std::vector<Axis>& axes) {
      double grid_best_sc = try_setting(proto, off);
      Msrc12Protocol grid_best = proto;
      std::vector<std::size_t> at(axes.size(), 0);
      for (std::size_t i = axes.size(); i > 0;) {
        Msrc12Protocol p = proto;
        nlohmann::json keys = nlohmann::json::object();
        for (std::size_t k = 0; k < axes.size(); ++k) {
          axes[k].set(p, axes[k].values[at[k]]);
          keys[axes[k].key] = axes[k].values[at[k]];
        }
        const double sc = try_setting(p, keys);
        if (sc > grid_best_sc) { grid_best_sc = sc; grid_best = p; }
        for (i = axes.size(); i > 0 && ++at[i - 1] == axes[i - 1].values.size(); --i) at[i - 1] = 0;  // odometer
      }
      proto = grid_best;
    };
    if (a.has("--tune-fusion"))  // the second detector's strictness, right after per-gesture a (1: as strict)
      tune_grid({{"fusion_extra_a_factor", proto.fusion_extra_a_factor}},
                {{"fusion_extra_a_factor", {0.5, 0.6, 0.7, 0.8, 0.9}, [](auto& p, const auto& v) { p.fusion_extra_a_factor = v; }}});
    if (a.has("--tune-self"))  // self-calibrated threshold on top of per-gesture a (T = 0: off)
      tune_grid({{"self_target", proto.self_target}},
                {{"self_target", {0.3, 0.4, 0.5, 0.6}, [](auto& p, const auto& v) { p.self_target = v; }},
                 {"self_cap", {1.25, 1.5, 2.0}, [](auto& p, const auto& v) { p.self_cap = v; }}});
    if (a.has("--tune-confirm-gain"))  // the confirmation's minimum gain at the chosen setting (0: off)
      tune_grid({{"confirm_min_gain", proto.trigger.confirm_min_gain}},
                {{"confirm_min_gain", {0.02, 0.05, 0.1}, [](auto& p, const auto& v) { p.trigger.confirm_min_gain = v; }}});
    if (a.has("--tune-confirm-score"))  // a shorter wait for confident candidates (0: off)
      tune_grid({{"confirm_score_ref", proto.trigger.confirm_score_ref}},
                {{"confirm_score_ref", {0.3, 0.5, 0.8, 1.0}, [](auto& p, const auto& v) { p.trigger.confirm_score_ref = v; }}});
    if (a.has("--tune-rearm"))  // re-arming with overlap at the chosen setting (0: off)
      tune_grid({{"rearm_overlap", proto.trigger.rearm_overlap}},
                {{"rearm_overlap", {0.25, 0.4, 0.55}, [](auto& p, const auto& v) { p.trigger.rearm_overlap = v; }}});
    if (a.has("--tune-adapt"))  // online template adaptation at the chosen setting (M = 0: off)
      tune_grid({{"adapt_max", proto.trigger.adapt_max}, {"adapt_confidence", proto.trigger.adapt_confidence}},
                {{"adapt_max", {1, 2, 3}, [](auto& p, const auto& v) { p.trigger.adapt_max = v.template get<int>(); }},
                 {"adapt_confidence", {0.3, 0.6, 1.0}, [](auto& p, const auto& v) { p.trigger.adapt_confidence = v; }},
                 {"adapt_authored_only", {false, true}, [](auto& p, const auto& v) { p.trigger.adapt_authored_only = v; }},
                 {"adapt_eps_factor", {1.0, 0.7}, [](auto& p, const auto& v) { p.trigger.adapt_eps_factor = v; }}});
    if (a.has("--tune-relative"))  // relative acceptance at the chosen setting (rho = 0: off)
      // S_max = 2 (1.5 / 2.5 / 3 gave the same or nearly the same train figures in exploration).
      tune_grid({{"relative_ratio", proto.trigger.relative_ratio}},
                {{"relative_ratio", {0.5, 0.6, 0.7, 0.8},
                  [](auto& p, const auto& v) { p.trigger.relative_ratio = v; p.trigger.relative_max_score = 2.0; }},
                 {"relative_quantile", {0.5, 0.75, 0.9}, [](auto& p, const auto& v) { p.trigger.relative_quantile = v; }},
                 {"relative_window_s", {3.0, 6.0}, [](auto& p, const auto& v) { p.trigger.relative_window_s = v; }},
                 {"relative_confirm_s", {0.5, 0.8}, [](auto& p, const auto& v) { p.trigger.relative_confirm_s = v; }}});
    if (a.has("--tune-expect"))  // expected-time acceptance at the chosen setting (S = 0: off)
      tune_grid({{"expect_max_score", proto.trigger.expect_max_score}},
                {{"expect_max_score", {1.3, 1.6, 2.0}, [](auto& p, const auto& v) { p.trigger.expect_max_score = v; }},
                 {"expect_tolerance", {0.1, 0.2, 0.3}, [](auto& p, const auto& v) { p.trigger.expect_tolerance = v; }},
                 {"expect_cycles", {1, 3}, [](auto& p, const auto& v) { p.trigger.expect_cycles = v.template get<int>(); }},
                 {"expect_tempo_gain", {0.0, 0.3, 0.6}, [](auto& p, const auto& v) { p.trigger.expect_tempo_gain = v; }}});
    if (a.has("--tune-library"))  // gesture library last, on top of everything chosen above (M = 0: off)
      tune_grid({{"library_templates", proto.library_templates}},
                {{"library_templates", {1, 2, 4}, [](auto& p, const auto& v) { p.library_templates = v.template get<std::size_t>(); }},
                 {"library_eps_factor", {0.6, 0.8, 1.0}, [](auto& p, const auto& v) { p.library_eps_factor = v; }}});
    if (a.has("--tune-own"))  // the user's other sessions, after the library (M = 0: off)
      tune_grid({{"own_templates", proto.own_templates}},
                {{"own_templates", {1, 2, 3, 5}, [](auto& p, const auto& v) { p.own_templates = v.template get<std::size_t>(); }},
                 {"own_eps_factor", {0.6, 0.8, 1.0}, [](auto& p, const auto& v) { p.own_eps_factor = v; }}});
    // Progress: smoothing x the user's tempo (weight w on the mean of the last N acted cycles;
    // w = 0: the authored tempo): lowest mean error on train.
    double best_prog = 1e9;
    for (double sm : {0.0, 0.2, 0.4, 0.8, 1.2})
      for (auto [w, n] : std::vector<std::pair<double, std::size_t>>{{0.0, 1}, {0.5, 1}, {0.5, 3}, {0.5, 10}, {1.0, 1}, {1.0, 3}, {1.0, 10}}) {
        if (sm == 0.0 && w > 0.0) continue;  // the tempo only starts the smoothing tracker
        Msrc12Protocol p = proto;
        p.progress.smoothing = sm;
        p.progress_user_tempo = w;
        p.progress_user_cycles = n;
        const double e = summarize_msrc(run(train, p, false), p.window_s)["progress"]["error_pct"]["mean"].get<double>();
        tuning.push_back({{"progress_smoothing", sm}, {"progress_user_tempo", w}, {"progress_user_cycles", n},
                          {"progress_error_mean_pct", e}});
        std::cerr << "tune progress smoothing=" << sm << " user_tempo=" << w << " user_cycles=" << n << " error=" << e << "\n";
        if (e < best_prog) { best_prog = e; proto.progress.smoothing = sm; proto.progress_user_tempo = w; proto.progress_user_cycles = n; }
      }
  }
  std::cerr << "fold " << (train_parity + 1) << ": " << train.size() << " train pairs, " << test.size() << " test pairs\n";
  proto.teach_misses = teach;
  proto.rival_ratio = rival_ratio;
  if (rival_ratio > 0.0) {  // every person's authored repetitions of every gesture
    auto lib = positions_library(seqs, proto, {});
    if (!lib) return lib.error();
    std::cerr << "competing gestures: " << (*lib)->entries.size() << " authored repetitions\n";
    proto.rivals = *lib;
  }
  auto rtrain = run(train, proto, true);
  auto rtest = run(test, proto, true);
  nlohmann::json report{{"command", "eval-msrc12"}, {"dataset", dir.string()}, {"params", protocol_json(proto)},
                        {"split", train_parity ? "persons alternately test/train in sorted order (--swap-split)" : "persons alternately train/test in sorted order"},
                        {"protocol", within ? "within: author from the first repetitions of a sequence, act with its later ones"
                                            : "cross: author from sequence A, act with the other sequence B of that person and gesture"},
                        {"train", summarize_msrc(rtrain, proto.window_s)}, {"test", summarize_msrc(rtest, proto.window_s)}};
  if (!tuning.empty()) report["tuning"] = tuning;
  if (embed) report["embedding"] = embed_log;
  std::vector<double> es;
  for (const auto& r : rtest) for (double e : r.errors_s) es.push_back(1000.0 * e);
  report["samples"] = {{"trigger_abs_error_ms_test", es}};
  const auto pairs_json = [](const std::vector<Msrc12PairResult>& rs) {  // to see where misses come from
    nlohmann::json per_pair = nlohmann::json::array();
    for (const auto& r : rs)
      per_pair.push_back({{"author", r.author}, {"act", r.act}, {"action_points", r.action_points},
                          {"matched", r.matched}, {"false_detections", r.false_detections},
                          {"detections_s", r.detections}, {"detection_scores", r.detection_scores}, {"detection_off_plane", r.detection_off_plane}, {"plane_reference", r.plane_reference}, {"rival_vetoes", r.rival_vetoes}, {"spatial_vetoes", r.spatial_vetoes}, {"spatial_reference", r.spatial_reference}, {"rival_gestures", r.rival_gestures}, {"missed_s", r.missed_aps},
                          {"missed_min_score", r.missed_min_score}, {"missed_nearest_firing_s", r.missed_nearest_firing_s},
                          {"missed_end_gate_frames", r.missed_gate_tail}, {"missed_too_short_frames", r.missed_gate_short},
                          {"false_s", r.false_firings}, {"false_nearest_ap_s", r.false_nearest_ap_s},
                          {"verified_s", r.verified_firings}, {"taught_s", r.taught}, {"taught_scores", r.taught_scores}, {"taught_stored", r.taught_stored},
                          {"self_score", std::isfinite(r.self_score) ? nlohmann::json(r.self_score) : nlohmann::json(nullptr)},
                          {"self_factor", r.self_factor}});
    return per_pair;
  };
  report["test_pairs"] = pairs_json(rtest);
  report["train_pairs"] = pairs_json(rtrain);
  report["train_diagnostics"] = diagnostics(rtrain, proto.window_s);
  report["test_diagnostics"] = diagnostics(rtest, proto.window_s);
  report["test_progress_by_actual_pct"] = progress_by_actual(rtest);
  if (a.has("--other-gestures")) report["test_other_gestures"] = other_gestures(seqs, test, proto, within);
  return FoldRun{std::move(report), std::move(rtrain), std::move(rtest), std::move(proto)};
}

}  // namespace hrc::collaboration::cli
