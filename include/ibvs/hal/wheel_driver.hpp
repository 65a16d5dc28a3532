// Whatever turns the wheels: the loop hands it (ω_r, ω_l) in rad/s, or tells it to stop.
#pragma once

#include <concepts>

#include "ibvs/hal/io_status.hpp"
#include "ibvs/types.hpp"

namespace ibvs::hal {

/// A wheel driver for scalar D::Scalar. send() commands right/left wheel angular speeds [rad/s]
/// (the paper's order, eq 9); stop() commands zero speed. Both report what the link did; a
/// status other than ok means the command may not have reached the wheels.
/// Implementation: hal::ProtocolWheelDriver over any SerialPort.
template <class D>
concept WheelDriver = requires {
  typename D::Scalar;
}
&&requires(D& driver, const WheelSpeeds<typename D::Scalar>& speeds) {
  { driver.send(speeds) } -> std::same_as<IoStatus>;
  { driver.stop() } -> std::same_as<IoStatus>;
};

}  // namespace ibvs::hal
