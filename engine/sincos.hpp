#pragma once
// sin and cos of many angles at once, for the rotations of all Gauss points of a stage (issue
// 20: one libm sincos per point was a quarter of an RK4 step). Plain loops over arrays without
// calls, which the compiler vectorizes; accurate to about one unit in the last place (the test
// compares with std::sin and std::cos), so results differ from libm's only by round-off.
namespace efgsim {

// s[i] = sin x[i], c[i] = cos x[i] for i < n [rad]. |x| beyond 1e5 rad and non-finite x go
// to std::sin / std::cos. The arrays may not overlap.
void sinCos(const double* __restrict x, int n, double* __restrict s, double* __restrict c);

}  // namespace efgsim
