// fhc-docgen OUTDIR: writes OUTDIR/man1/<tool>.1 and OUTDIR/completions/<tool> for the
// five tools, from their option tables (run at build time by lib/commands/CMakeLists.txt).
#include <filesystem>
#include <fstream>
#include <iostream>

#include "fhc/commands/docs.h"

int main(int argc, char** argv) {
  if (argc != 2) {
    std::cerr << "usage: fhc-docgen OUTDIR\n";
    return 64;
  }
  const std::filesystem::path root = argv[1];
  std::filesystem::create_directories(root / "man1");
  std::filesystem::create_directories(root / "completions");
  for (const fhc::commands::ToolInfo& tool : fhc::commands::Tools()) {
    const std::string name(tool.name);
    std::ofstream(root / "man1" / (name + ".1")) << fhc::commands::ManPage(tool);
    std::ofstream(root / "completions" / name) << fhc::commands::BashCompletion(tool);
  }
  std::cout.flush();
  return 0;
}
