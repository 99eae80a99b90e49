#include "fhc/tune/session_case.h"

#include <utility>

#include "fhc/config/binder.h"
#include "fhc/coord/coordinator.h"
#include "fhc/core/number_format.h"
#include "fhc/core/status.h"
#include "fhc/experiment/manifest.h"
#include "fhc/session/session.h"
#include "fhc/tune/shape.h"

namespace fhc::tune {

namespace {

// An error about a session names it first, as every other session error does.
[[noreturn]] void Rethrow(const Error& e, const std::filesystem::path& dir) {
  const std::string what = e.what();
  if (what.rfind(dir.string(), 0) == 0) throw e;
  throw Error(e.code(), dir.string() + ": " + what);
}

std::string Length(double metres) { return FormatShortest(metres * 1e3) + " mm"; }

}  // namespace

SessionCaseSource ReadSessionCase(const SessionInput& input,
                                  std::span<const std::string> overrides) {
  SessionCaseSource s;
  s.name = input.dir.lexically_normal().string();
  s.dir = input.dir;
  try {
    const session::Session session = session::ReadSession(input.dir);
    s.setup = experiment::ReadSessionConfig(session, overrides);
    replay::RequireRerunnable(s.setup, "tuning",
                              " (record it with fhc-capture --exercise, which stores it)");
    experiment::ApplyListedSubject(input.subject, input.dir, s.setup.config.subject.id);
    s.span = replay::RerunSpan(session);
    s.status = std::string(config::EnumName(session.metadata.status));
    s.rig = input.plant->Rig(s.setup, session);
    s.plant = input.plant->Name();
  } catch (const Error& e) {
    Rethrow(e, input.dir);
  }
  return s;
}

std::string CommonSubject(std::span<const SessionCaseSource> training,
                          std::span<const SessionCaseSource> held_out) {
  const SessionCaseSource& first = training.front();
  const std::string& subject = first.setup.config.subject.id;
  auto check = [&](const SessionCaseSource& s, const char* role) {
    const std::string& id = s.setup.config.subject.id;
    if (id == subject) return;
    const auto name = [](const std::string& x) {
      return x.empty() ? "none recorded" : "'" + x + "'";
    };
    throw Error(ExitCode::kDataError,
                s.name + ": " + role + " session of subject " + name(id) + ", but " + first.name +
                    " is of subject " + name(subject) +
                    ": fhc-tune tunes one subject's coordinator on that subject's sessions "
                    "(give a manifest's subject column or --set subject.id=ID for sessions "
                    "recorded without one)");
  };
  for (const SessionCaseSource& s : training) check(s, "training");
  for (const SessionCaseSource& s : held_out) check(s, "held-out");
  return subject;
}

TunedCoordinator CommonCoordinator(std::span<const SessionCaseSource> sessions) {
  const SessionCaseSource& first = sessions.front();
  auto predictive = [](const SessionCaseSource& s) {
    return s.setup.config.control.coordinator == coord::CoordinatorType::kPredictive;
  };
  auto type = [](const SessionCaseSource& s) {
    return std::string(coord::CoordinatorTypeName(s.setup.config.control.coordinator));
  };
  for (const SessionCaseSource& s : sessions) {
    if (predictive(s) == predictive(first)) continue;
    throw Error(ExitCode::kConfig,
                s.name + ": recorded with the " + type(s) + " coordinator, but " + first.name +
                    " with the " + type(first) +
                    " one: fhc-tune tunes one coordinator on sessions recorded with it (the "
                    "predictive coordinator's parameters or the fuzzy shape, not both; tune "
                    "them separately, or make them agree with --set "
                    "control.coordinator.type=TYPE)");
  }
  return predictive(first) ? TunedCoordinator::kPredictive : TunedCoordinator::kFuzzy;
}

coord::CoordinatorParams<double> CommonStartShape(std::span<const SessionCaseSource> sessions) {
  const SessionCaseSource& first = sessions.front();
  const coord::CoordinatorParams<double>& start = first.setup.config.control.coordinator_params;
  const bool predictive = CommonCoordinator(sessions) == TunedCoordinator::kPredictive;
  for (const SessionCaseSource& s : sessions) {
    const coord::CoordinatorParams<double>& p = s.setup.config.control.coordinator_params;
    auto differ = [&](const std::string& key, const std::string& a, const std::string& b) {
      throw Error(ExitCode::kDataError,
                  s.name + ": recorded with control.coordinator." + key + " = " + b + ", but " +
                      first.name + " with " + a +
                      ": tuning starts from the one coordinator the sessions share (make them "
                      "agree with --set control.coordinator." +
                      key + "=VALUE)");
    };
    if (p.epsilon != start.epsilon) differ("epsilon", Length(start.epsilon), Length(p.epsilon));
    if (predictive) {  // what the predictive coordinator uses: δ and its own twelve values
      if (p.zero_band != start.zero_band) {
        differ("zero_band", Length(start.zero_band), Length(p.zero_band));
      }
      const coord::PredictiveParams &a = start.predictive, &b = p.predictive;
      struct Value {
        const char* key;
        double a, b;
        char unit;  // 's', 'm' or '1'
      };
      const Value values[] = {{"lookahead", a.lookahead, b.lookahead, 's'},
                              {"rate_filter_tau", a.rate_filter_tau, b.rate_filter_tau, 's'},
                              {"engage_ratio", a.engage_ratio, b.engage_ratio, '1'},
                              {"release_ratio", a.release_ratio, b.release_ratio, '1'},
                              {"dwell", a.dwell, b.dwell, 's'},
                              {"gain", a.gain, b.gain, '1'},
                              {"response_time", a.response_time, b.response_time, 's'},
                              {"lead", a.lead, b.lead, '1'},
                              {"fade", a.fade, b.fade, 's'},
                              {"r_limit", a.r_limit, b.r_limit, 'm'},
                              {"share_floor", a.share_floor, b.share_floor, 'm'},
                              {"disturbance_gain", a.disturbance_gain, b.disturbance_gain, '1'}};
      for (const Value& v : values) {
        if (v.a == v.b) continue;
        auto text = [&](double x) {
          return v.unit == 'm'   ? Length(x)
                 : v.unit == 's' ? FormatShortest(x * 1e3) + " ms"
                                 : FormatShortest(x);
        };
        differ(std::string("predictive.") + v.key, text(v.a), text(v.b));
      }
      continue;
    }
    for (int k = 0; k < kNumShapeParams; ++k) {
      const double a = GetShape(start, k), b = GetShape(p, k);
      if (a == b) continue;
      const std::string key(kShapeParamNames[static_cast<std::size_t>(k)]);
      if (IsRatio(k)) differ(key, FormatShortest(a), FormatShortest(b));
      differ(key, Length(a), Length(b));
    }
  }
  return start;
}

}  // namespace fhc::tune
