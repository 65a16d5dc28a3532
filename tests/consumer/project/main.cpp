// A downstream program: builds against ibvs::ibvs and checks one control step.
#include <cstdio>

#include <ibvs/ibvs.hpp>

int main() {
  const ibvs::DiffDrive<float> robot{0.03f, 0.2f};
  const auto mount = ibvs::CameraMount<float>::forward_looking({0.1f, 0.f, 0.2f});
  ibvs::Features<float, 4> s_star;
  s_star << -0.1f, -0.1f, 0.1f, -0.1f, 0.1f, 0.1f, -0.1f, 0.1f;
  ibvs::IbvsLaw<float, 4> law(robot, mount, s_star, ibvs::Depths<float, 4>::Constant(1.f));
  const ibvs::Command<float> c = law.step(s_star * 0.9f);  // target farther: drive forward
  const bool forward = c.ok() && c.wheels(0) > 0.f && c.wheels(1) > 0.f;
  std::printf("ibvs %d.%d.%d: %s, wheels %.3f %.3f\n", ibvs::version_major, ibvs::version_minor,
              ibvs::version_patch, ibvs::to_string(c.status), c.wheels(0), c.wheels(1));
  return forward ? 0 : 1;
}
