cmake_minimum_required(VERSION 3.25)
project(relume VERSION 0.1.0 LANGUAGES CXX)

option(RELUME_BUILD_TESTS "Build the test suite" ON)
option(RELUME_BUILD_STUDIO "Build the studio's parts (its Qt GL context; needs Qt 6)" ON)
option(RELUME_WERROR "Treat warnings in Relume's own code as errors" OFF)

set(CMAKE_CXX_STANDARD 23)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

# Built as Debian builds its packages (dpkg-buildflags): hardened, and without a path of the build
# machine inside the binaries (__FILE__ in OpenCV's assertions becomes relative to the source tree).
add_compile_options(-ffile-prefix-map=${PROJECT_SOURCE_DIR}/= -fstack-protector-strong
                    $<$<NOT:$<CONFIG:Debug>>:-D_FORTIFY_SOURCE=2>)
add_link_options(-Wl,-z,relro -Wl,-z,now)

find_package(Threads REQUIRED)
find_package(Eigen3 3.4 REQUIRED NO_MODULE)
find_package(OpenCV 4 REQUIRED COMPONENTS core imgproc imgcodecs calib3d mcc)
find_package(OpenMesh REQUIRED)
find_package(nlohmann_json 3 REQUIRED)
find_package(TinyGLTF REQUIRED)
find_package(CLI11 REQUIRED)
find_package(ZLIB REQUIRED)
find_package(OpenSSL 3 REQUIRED COMPONENTS Crypto)
find_package(PkgConfig REQUIRED)
pkg_check_modules(LIBRAW REQUIRED IMPORTED_TARGET libraw_r)
pkg_check_modules(LIBEXIF REQUIRED IMPORTED_TARGET libexif)
pkg_check_modules(LIBXML2 REQUIRED IMPORTED_TARGET libxml-2.0)
pkg_check_modules(EPOXY REQUIRED IMPORTED_TARGET epoxy)
pkg_check_modules(GPHOTO2 REQUIRED IMPORTED_TARGET libgphoto2)

# Warnings for our own targets only; third-party headers come in as SYSTEM.
add_library(relume_warnings INTERFACE)
target_compile_options(relume_warnings INTERFACE -Wall -Wextra -Wpedantic -Wshadow -Wno-missing-field-initializers)
if(RELUME_WERROR)
  target_compile_options(relume_warnings INTERFACE -Werror)
endif()

# relume_module(NAME SOURCES... DEPS ...): one library per folder of lib/, alias relume::NAME.
function(relume_module name)
  cmake_parse_arguments(M "" "" "SOURCES;DEPS;PRIVATE_DEPS" ${ARGN})
  add_library(relume_${name} STATIC ${M_SOURCES})
  add_library(relume::${name} ALIAS relume_${name})
  target_include_directories(relume_${name} PUBLIC ${PROJECT_SOURCE_DIR}/lib)
  target_link_libraries(relume_${name} PUBLIC ${M_DEPS} PRIVATE relume_warnings ${M_PRIVATE_DEPS})
endfunction()

add_subdirectory(lib)
add_subdirectory(app/cli)
if(RELUME_BUILD_STUDIO)
  add_subdirectory(app/studio)
endif()
include(packaging/cpack.cmake)

if(RELUME_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
