// The simulator: world, camera, motors, the closed loop, runs and their logs.
#pragma once

#include "ibvs/sim/camera_sensor.hpp"
#include "ibvs/sim/csv_log.hpp"
#include "ibvs/sim/depth_estimate.hpp"
#include "ibvs/sim/run.hpp"
#include "ibvs/sim/simulation.hpp"
#include "ibvs/sim/target.hpp"
#include "ibvs/sim/wheel_motors.hpp"
