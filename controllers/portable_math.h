// atan2, sin and cos for float built from IEEE 754 basic operations only
// (+, -, *, /, comparisons), so that the same inputs give the same bits on
// every conforming target: the host (x86-64 SSE, glibc) and the device
// (Cortex-M7 FPv5, newlib) alike. The C libraries' float functions are not
// correctly rounded and differ in the last bit (glibc 2.36 and newlib 4.3
// atan2f disagree on a few steps of every walking trial; tests/firmware
// found it), which would break the bit-for-bit agreement between tuning on
// the host and the controller on the device. Requires round-to-nearest and
// no fused multiply-add contraction (-ffp-contract=off, both builds).
//
// Method (Cody and Waite, "Software Manual for the Elementary Functions",
// 1980): atan reduced to |z| <= tan(pi/8) with atan(t) = pi/4 + atan((t-1)/
// (t+1)); sin/cos reduced by the nearest multiple k of pi/2 in three parts
// (the first two exact for |k| < 2^11) to |r| <= pi/4. The odd/even
// polynomials were fitted for minimum relative error on those intervals
// (weighted least squares, double precision): relative error of the
// polynomial below 2.1e-8 (atan), 3.8e-9 (sin), 1.2e-10 (cos); evaluated in
// float the functions stay within 2 ulp plus 1e-7 rad of the exact value
// (tests/controllers/portable_math_test.cpp).
//
// Domain: any float. sin/cos are accurate for |x| <= 1e4 (the reduction
// loses accuracy beyond, deterministically); NaN or infinite in gives NaN.
#ifndef ANKLETUNE_CONTROLLERS_PORTABLE_MATH_H_
#define ANKLETUNE_CONTROLLERS_PORTABLE_MATH_H_

namespace ankletune::controllers {

// Angle of (x, y) in [-pi, pi], with the signed-zero and infinity cases of
// C's atan2.
float PortableAtan2(float y, float x);
float PortableSin(float x);
float PortableCos(float x);

}  // namespace ankletune::controllers

#endif  // ANKLETUNE_CONTROLLERS_PORTABLE_MATH_H_
