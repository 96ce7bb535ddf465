// The one Catch2 main shared by every test executable. It always passes "-w NoTests", so a run
// whose filter matches no test case fails (exit 2) instead of passing silently: CTest runs one
// case per process by name, and a name Catch2 cannot match (CTest cuts names at ';') must not
// count as a pass.
#define CATCH_CONFIG_RUNNER
#include <catch2/catch.hpp>

#include <vector>

int main(int argc, char** argv) {
  static char warn[] = "-w";
  static char no_tests[] = "NoTests";
  std::vector<char*> args(argv, argv + argc);
  args.insert(args.begin() + (argc > 0 ? 1 : 0), {warn, no_tests});
  Catch::Session session;
  return session.run(static_cast<int>(args.size()), args.data());
}
