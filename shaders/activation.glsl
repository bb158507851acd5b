// Activations shared by the kernels' epilogues (values of the push constant
// `activation`): 0 none, 1 ReLU, 2 ReLU6, 3 sigmoid (logistic). 4, PReLU,
// needs a slope per output channel: kernels that take slopes call prelu().
float prelu(float x, float slope) { return x >= 0.0 ? x : slope * x; }

float activate(float x, uint activation) {
  if (activation == 1u) return max(x, 0.0);
  if (activation == 2u) return clamp(x, 0.0, 6.0);
  if (activation == 3u) return 1.0 / (1.0 + exp(-x));
  return x;
}

// Four channels at once (the C4 kernels' epilogues); slope: their PReLU slopes.
vec4 activate4(vec4 v, uint activation, vec4 slope) {
  if (activation == 4u) return vec4(prelu(v.x, slope.x), prelu(v.y, slope.y), prelu(v.z, slope.z), prelu(v.w, slope.w));
  return vec4(activate(v.x, activation), activate(v.y, activation), activate(v.z, activation), activate(v.w, activation));
}
