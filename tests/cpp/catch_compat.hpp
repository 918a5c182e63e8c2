#pragma once
// The one place where Catch2 v2 (Debian's package) and v3 differ for our tests.
#if defined(SED_CATCH3)
#include <catch2/catch_all.hpp>
using Catch::Approx;
#else
#include <catch2/catch.hpp>
#endif
