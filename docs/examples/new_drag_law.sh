# Adding a drag law in C++: one new header and its type in the registry. This script does it on
# a copy of the sources, builds and installs that libsed, and runs the new law's tests against it.
set -euo pipefail
root=$(cd "$(dirname "$0")/../.." && pwd)
mkdir -p src && cp -r "$root/CMakeLists.txt" "$root/libsed" src/

# 1. The new file: the law's struct (name, from, g).
cp "$root/docs/examples/cpp/haider_levenspiel.hpp" src/libsed/include/libsed/drag/
# 2. The registry: include it, and name its type in DragModel.
sed -i 's|^// included here and named in the registry below.$|&\n#include "libsed/drag/haider_levenspiel.hpp"|' \
  src/libsed/include/libsed/drag/drag.hpp
sed -i 's|^using DragModel = std::variant<\(.*\)>;$|using DragModel = std::variant<\1, HaiderLevenspiel>;|' \
  src/libsed/include/libsed/drag/drag.hpp
grep -n "haider_levenspiel.hpp\|HaiderLevenspiel>" src/libsed/include/libsed/drag/drag.hpp

# 3. Build and install that libsed (no optimisation: this checks the code, not its speed), then
#    build the law's tests against it and run them.
cmake -S src -B build -G Ninja -DCMAKE_BUILD_TYPE=Debug -DSED_BUILD_TESTS=OFF -DSED_NATIVE=OFF \
  -DCMAKE_INSTALL_PREFIX="$PWD/prefix" > build.log
cmake --build build --target install -j 2 >> build.log
cmake -S "$root/docs/examples/cpp" -B check -G Ninja -DCMAKE_PREFIX_PATH="$PWD/prefix" > check.log
cmake --build check >> check.log
./check/check_haider_levenspiel
