// The Catch2 session of the test binary. The binary links SystemC, whose library provides main()
// and calls sc_main(), so the session runs from there.
#define CATCH_CONFIG_RUNNER
#include <catch2/catch.hpp>
#include <systemc>

int sc_main(int argc, char** argv) { return Catch::Session().run(argc, argv); }
