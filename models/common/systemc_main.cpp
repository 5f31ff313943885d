// main() for the project's SystemC programs: SystemC prints its banner on stderr before sc_main
// unless SC_COPYRIGHT_MESSAGE=DISABLE, which would break the one-line errors the command line
// promises. A user main() that calls sc_elab_and_sim is SystemC's documented alternative to the
// library's own main().
#include <cstdlib>

#include <systemc>

int main(int argc, char** argv) {
  setenv("SC_COPYRIGHT_MESSAGE", "DISABLE", 0);  // 0: a user's own setting wins
  return sc_core::sc_elab_and_sim(argc, argv);
}
