#pragma once
// The elastic-joint arm of the tests (and of config/elastic_joint_arm/tomei_pd.yaml): two
// links of unequal mass and length, the centres of mass off the links' middles, stiff
// enough springs for Tomei's condition with the tests' gains, light motor damping.
#include "rtmanip/models/elastic_joint_arm.hpp"

namespace rtmanip::test {

inline ElasticJointArmParams<double> elastic_joint_test_arm() {
  ElasticJointArmParams<double> p;
  p.mass << 1.7, 0.9;
  p.length << 0.6, 0.45;
  p.com << 0.27, 0.21;
  p.inertia << 0.051, 0.017;
  p.rotor_inertia << 0.35, 0.12;
  p.stiffness << 150.0, 60.0;
  p.motor_damping << 0.4, 0.2;
  p.g = 9.81;
  return p;
}

}  // namespace rtmanip::test
