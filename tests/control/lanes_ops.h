// The far field's lane operations on fixed inputs (tests/control/lanes_test.cc): included once with the SSE2
// lanes and once, inside namespace plain, with the portable ones. Expects lanes::* in scope.
inline void lanes_ops(const double* x, const double* y, double* out, int* mask_bits) {
  using herd::control::lanes::Lanes;
  namespace L = herd::control::lanes;
  const Lanes X = L::load(x), Y = L::load(y);
  const Lanes r2 = X * X + Y * Y, inv2 = L::set1(1.0) / r2, inv3 = sqrt(r2) * inv2 * inv2;  // as the walk
  const Lanes far = ge(r2, L::set1(0.5)), big = gt(X, Y);
  L::store(select(far, inv3, max(X - Y, L::set1(0.25))) & L::lane_mask(0b1011), out);
  L::store((inv2 & big) + X * inv3, out + 4);
  mask_bits[0] = L::bits(far);
  mask_bits[1] = L::bits(big & L::lane_mask(0b0110));
}
