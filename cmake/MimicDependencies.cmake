# Third-party packages, all from Debian. Each becomes an imported target; only the modules that
# wrap a library link it (see the layering check in scripts/check_layering.sh).
find_package(PkgConfig REQUIRED)
find_package(Eigen3 3.4 REQUIRED NO_MODULE)
find_package(GTest REQUIRED)
find_package(benchmark REQUIRED)
find_package(Threads REQUIRED)
pkg_check_modules(MIMIC_BULLET REQUIRED IMPORTED_TARGET bullet-float64)
pkg_check_modules(MIMIC_BOX2D REQUIRED IMPORTED_TARGET box2d)
find_package(nlohmann_json 3 REQUIRED)
find_package(CLI11 REQUIRED)
