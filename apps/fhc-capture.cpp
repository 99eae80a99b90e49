// fhc-capture: everything lives in lib/commands (commands.h); this main only calls its command.
#include "fhc/commands/commands.h"

int main(int argc, char** argv) {
  return fhc::commands::Main("fhc-capture", fhc::commands::RunCapture, argc, argv);
}
