# BeagleBone Black: AM335x, Cortex-A8 with NEON, armhf. Cross-compiles with Debian's
# g++-arm-linux-gnueabihf against the multiarch armhf libraries (dpkg --add-architecture armhf)
# and runs the built programs under qemu-arm, so ctest works on the build machine.
set(CMAKE_SYSTEM_NAME Linux)
set(CMAKE_SYSTEM_PROCESSOR armv7l)

set(CMAKE_C_COMPILER arm-linux-gnueabihf-gcc)
set(CMAKE_CXX_COMPILER arm-linux-gnueabihf-g++)
set(CMAKE_C_FLAGS_INIT "-mcpu=cortex-a8 -mfpu=neon -mfloat-abi=hard")
set(CMAKE_CXX_FLAGS_INIT "-mcpu=cortex-a8 -mfpu=neon -mfloat-abi=hard")

# Debian multiarch: armhf libraries and their CMake packages live in /usr/lib/arm-linux-gnueabihf,
# headers are shared in /usr/include, Eigen's package is architecture independent.
set(CMAKE_LIBRARY_ARCHITECTURE arm-linux-gnueabihf)
set(CMAKE_FIND_ROOT_PATH /usr/arm-linux-gnueabihf /usr)
set(CMAKE_FIND_ROOT_PATH_MODE_PROGRAM NEVER)
set(CMAKE_FIND_ROOT_PATH_MODE_LIBRARY ONLY)
set(CMAKE_FIND_ROOT_PATH_MODE_INCLUDE BOTH)
set(CMAKE_FIND_ROOT_PATH_MODE_PACKAGE BOTH)

# The armhf glibc of the multiarch tree, so qemu needs no -L.
set(CMAKE_CROSSCOMPILING_EMULATOR qemu-arm)
