// The core of ibvs: everything a control loop needs, with no hardware and no OS dependency.
#pragma once

#include "ibvs/angle.hpp"
#include "ibvs/camera.hpp"
#include "ibvs/feature_check.hpp"
#include "ibvs/gain.hpp"
#include "ibvs/ibvs_law.hpp"
#include "ibvs/interaction.hpp"
#include "ibvs/kinematics.hpp"
#include "ibvs/law.hpp"
#include "ibvs/lens_distortion.hpp"
#include "ibvs/limits.hpp"
#include "ibvs/monitor.hpp"
#include "ibvs/pseudo_inverse.hpp"
#include "ibvs/status.hpp"
#include "ibvs/twist.hpp"
#include "ibvs/types.hpp"
#include "ibvs/version.hpp"
