// floor(a / b) for a < 2^22 through a float division. llvmpipe has no vector
// integer division: `a / b` is a scalar `div` per lane (16 of them at 16
// lanes, about 10 cycles each), which were a third of the prologue of a
// convolution with one channel quad. float(a) is exact, and Vulkan's float
// division (2.5 ulp at most) leaves the estimate within 2 of the quotient
// below 2^22: two corrections each way.
uint quotient(uint a, uint b) {
  uint q = uint(float(a) / float(b));
  if (q * b > a) --q;
  if (q * b > a) --q;
  if ((q + 1u) * b <= a) ++q;
  if ((q + 1u) * b <= a) ++q;
  return q;
}
