#include "fhc/plot/figure_files.h"

#include <algorithm>
#include <atomic>
#include <exception>
#include <set>
#include <thread>

#include "fhc/core/dir_lock.h"
#include "fhc/plot/render.h"

namespace fhc::plot {

std::vector<std::filesystem::path> WriteFigureSet(const FigureSet& set,
                                                  const std::filesystem::path& dir,
                                                  const OutputOptions& options,
                                                  std::vector<std::string>* warnings) {
  if (!options.png && !options.svg && !options.pdf)
    throw Error(ExitCode::kUsage, "no output format selected");
  std::error_code ec;
  std::filesystem::create_directories(dir, ec);
  if (ec || !std::filesystem::is_directory(dir)) {
    throw Error(ExitCode::kCantCreate,
                dir.string() + ": cannot create the output directory" +
                    (ec ? ": " + ec.message() : std::string(" (a file is in the way)")));
  }
  // Another fhc-plot (or any fhc run) writing into the same directory is refused (73) before a
  // figure is written, rather than interleaving its figures with this one's.
  const DirectoryLock lock(dir);
  const std::size_t n = set.figures.size();
  std::vector<std::vector<std::string>> figure_warnings(n);
  std::vector<std::exception_ptr> errors(n);
  std::atomic<std::size_t> next{0};
  auto work = [&] {
    for (std::size_t i = next++; i < n; i = next++) {
      try {
        const Figure* figure = &set.figures[i].figure;
        Figure untitled;
        // A single panel's title is the figure's ("Fig. 8. ..."); several panels keep theirs,
        // which say which panel is which.
        const bool single = figure->panels.size() == 1 && !figure->panels[0].title.empty();
        if (options.no_title && (!figure->title.empty() || single)) {
          untitled = *figure;
          untitled.title.clear();
          if (single) untitled.panels[0].title.clear();
          figure = &untitled;
        }
        figure_warnings[i] = WriteFigure(*figure, options.render, dir / set.figures[i].stem,
                                         options.png, options.svg, options.pdf);
      } catch (const Error& e) {
        errors[i] = std::make_exception_ptr(Error(e.code(), set.figures[i].stem + ": " + e.what()));
      } catch (...) {
        errors[i] = std::current_exception();
      }
    }
  };
  const int threads = std::clamp(options.threads, 1, static_cast<int>(std::max<std::size_t>(n, 1)));
  std::vector<std::thread> pool;
  for (int t = 1; t < threads; ++t) pool.emplace_back(work);
  work();
  for (std::thread& t : pool) t.join();
  for (const std::exception_ptr& e : errors) {
    if (e) std::rethrow_exception(e);
  }
  std::vector<std::filesystem::path> files;
  std::set<std::string> seen;
  for (std::size_t i = 0; i < n; ++i) {
    if (options.png) files.push_back(dir / (set.figures[i].stem + ".png"));
    if (options.svg) files.push_back(dir / (set.figures[i].stem + ".svg"));
    if (options.pdf) files.push_back(dir / (set.figures[i].stem + ".pdf"));
    for (const std::string& w : figure_warnings[i]) {
      if (warnings != nullptr && seen.insert(w).second) warnings->push_back(w);
    }
  }
  return files;
}

session::Session LoadSession(const std::string& dir, const std::string& role) {
  try {
    return session::ReadSession(dir);
  } catch (const Error& e) {
    throw Error(e.code(), (role.empty() ? "" : role + ": ") + e.what());
  }
}

StreamedSession LoadStreamedSession(const std::string& dir, const std::string& role) {
  try {
    return StreamedSession::Read(dir);
  } catch (const Error& e) {
    throw Error(e.code(), (role.empty() ? "" : role + ": ") + e.what());
  }
}

}  // namespace fhc::plot
