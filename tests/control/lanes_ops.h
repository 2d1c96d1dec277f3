// The far field's lane operations on fixed inputs (tests/control/lanes_test.cc), over eight sheep in chunks of the
// set's width: included once per lane set with HERD_OPS_NS its namespace and HERD_OPS_TARGET its attribute.
HERD_OPS_TARGET inline void lanes_ops(const double* x, const double* y, double* out, int* mask_bits) {
  using namespace herd::control::lanes::HERD_OPS_NS;
  mask_bits[0] = mask_bits[1] = 0;
  for (int o = 0; o < 8; o += kWidth) {
    const int pattern = (0b10110110 >> o) & ((1 << kWidth) - 1), middle = (0b01100110 >> o) & ((1 << kWidth) - 1);
    const Lanes X = load(x + o), Y = load(y + o);
    const Lanes r2 = X * X + Y * Y, inv2 = set1(1.0) / r2, inv3 = sqrt(r2) * inv2 * inv2;  // as the walk
    const Lanes far = ge(r2, set1(0.5)), big = gt(X, Y);
    store(select(far, inv3, max(X - Y, set1(0.25))) & lane_mask(pattern), out + o);
    store((inv2 & big) + X * inv3, out + 8 + o);
    mask_bits[0] |= bits(far) << o;
    mask_bits[1] |= bits(big & lane_mask(middle)) << o;
  }
}
