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
