# Adding models in C++: each is one new header and one line in its registry. This script adds the
# worked examples (a drag law, a mixing-length closure and a contact law) to a copy of the
# sources, builds and installs that libsed, and runs each new model's tests against it.
set -euo pipefail
root=$(cd "$(dirname "$0")/../.." && pwd)
examples="$root/docs/examples/cpp"
mkdir -p src && cp -r "$root/CMakeLists.txt" "$root/libsed" src/
include=src/libsed/include/libsed

# The drag law: the new file, then the registry (include it, name its type in DragModel).
cp "$examples/haider_levenspiel.hpp" $include/drag/
sed -i 's|^// included here and named in the registry below.$|&\n#include "libsed/drag/haider_levenspiel.hpp"|' \
  $include/drag/drag.hpp
sed -i 's|^using DragModel = std::variant<\(.*\)>;$|using DragModel = std::variant<\1, HaiderLevenspiel>;|' \
  $include/drag/drag.hpp

# The closure: the new file, then the registry (include it, one line in algebraic_closures).
cp "$examples/rough_wall_length.hpp" $include/fluid/
sed -i 's|^// named in the registry below.$|&\n#include "libsed/fluid/rough_wall_length.hpp"|' \
  $include/fluid/closures.hpp
sed -i 's|^    {"van-driest", van_driest_length},$|&\n    {"rough-wall", rough_wall_length},|' \
  $include/fluid/closures.hpp
# The contact law: the new file, then the registry (include it, name its model in ContactModels).
cp "$examples/hertz_kuwabara_kono.hpp" $include/contact/
sed -i 's|^// The models, one header each, named in the registry below.$|&\n#include "libsed/contact/hertz_kuwabara_kono.hpp"|' \
  $include/contact/registry.hpp
sed -i 's|^using ContactModels = ModelList<\(.*\)>;$|using ContactModels = ModelList<\1, HertzKuwabaraKonoModel>;|' \
  $include/contact/registry.hpp
grep -n "haider_levenspiel.hpp\|HaiderLevenspiel>" $include/drag/drag.hpp
grep -n "rough_wall_length" $include/fluid/closures.hpp
grep -n "hertz_kuwabara_kono.hpp\|HertzKuwabaraKonoModel>" $include/contact/registry.hpp

# Build and install that libsed (no optimisation: this checks the code, not its speed), build the
# models' tests against it, and run them.
cmake -S src -B build -G Ninja -DCMAKE_BUILD_TYPE=Debug -DSED_BUILD_TESTS=OFF -DSED_NATIVE=OFF \
  -DCMAKE_INSTALL_PREFIX="$PWD/prefix" > build.log
cmake --build build --target install -j 2 >> build.log
cmake -S "$examples" -B check -G Ninja -DCMAKE_PREFIX_PATH="$PWD/prefix" > check.log
cmake --build check >> check.log
./check/check_haider_levenspiel
./check/check_rough_wall_length
./check/check_hertz_kuwabara_kono
