#include "fhc/tune/session_case.h"

#include <utility>

#include "fhc/config/binder.h"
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

coord::CoordinatorParams<double> CommonStartShape(std::span<const SessionCaseSource> sessions) {
  const SessionCaseSource& first = sessions.front();
  const coord::CoordinatorParams<double>& start = first.setup.config.control.coordinator_params;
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
