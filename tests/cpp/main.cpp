// Catch2 v2 needs a translation unit that defines main; v3 links Catch2WithMain instead.
#if !defined(SED_CATCH3)
#define CATCH_CONFIG_MAIN
#include <catch2/catch.hpp>
#endif
