#pragma once
// A TFLite graph on the Vulkan engine: every operator of the model becomes
// one or a few of the engine's kernels, recorded once into one Sequence and
// re-submitted per call. NHWC semantics are kept while the data lives in the
// engine's layout: rank-4 activations are stored [C][N][H][W], all
// other tensors row-major as TFLite orders them; RESHAPE, FULLY_CONNECTED and
// the graph's inputs and outputs convert between the two where it matters.
// Intermediate tensors are reused after their last reader (TensorPool).
// Each operator is recorded by its row of the operator table (operator.hpp).
//
// On CPU devices (lavapipe) the convolutions, element-wise sums and products,
// max pooling and channel concatenations run on channel quads instead, C4 =
// [ceil(C/4)][N][H][W][4] (compute/conv2d_c4.hpp): there one texel fetch reads a
// pixel's four channels, whatever the width, which is what made ResNet-50
// fast. A tensor then has a C4 value, a plain one or both: an operator that
// needs the other layout converts (to_c4 / from_c4) once, and the copy lives
// as long as the tensor. Padding channels of a C4 value are always zero, so
// every C4 operator may run on whole quads.
//
// A network may run a batch: the graph (of batch 1, as MediaPipe's are) is
// recorded for N images, every activation's leading dimension N, so one
// call runs N crops through each kernel once (the pose detector's tiles,
// every person's landmark crops). Inputs and outputs are then N images
// after one another, as TFLite's NHWC batches are.
#include <functional>
#include <map>
#include <memory>
#include <string>
#include <utility>
#include <vector>

#include "compute/conv2d.hpp"
#include "compute/conv2d_c4.hpp"
#include "compute/conv_depthwise_c4.hpp"
#include "compute/sequence.hpp"
#include "compute/tensor_pool.hpp"
#include "models/formats/tflite_model.hpp"

namespace vkm::models::tflite {

class OperatorRecorder;

class Network {
 public:
  enum class Layout { plain, c4 };
  // c4 on CPU devices with subgroup shuffles (the C4 convolution's kernels
  // need them), plain elsewhere; VKMOCAP_TFLITE_LAYOUT=plain|c4 overrides.
  static Layout layout_for(const Context& context);

  // outputs_needed: the indices of the graph outputs the caller reads (empty:
  // all). Operators no needed output depends on are not recorded (the pose
  // landmark model's segmentation mask and heatmap cost a third of its time).
  Network(Context& context, const Gemm& gemm, formats::tflite::Model model,
          const std::vector<std::size_t>& outputs_needed = {});
  // batch > 1: the graph for that many images; a formats::FormatError when
  // an operator of the graph cannot run batches (MediaPipe's crop
  // operators, activations whose leading dimension is not the batch).
  // pool: intermediate tensors shared with other networks that never run at
  // the same time as this one (null: its own).
  Network(Context& context, const Gemm& gemm, formats::tflite::Model model,
          const std::vector<std::size_t>& outputs_needed, Layout layout, uint32_t batch = 1,
          std::shared_ptr<TensorPool> pool = nullptr);
  // The same graph, outputs and layout for `batch` images, sharing `other`'s
  // weights (packed and uploaded once) and its pool of intermediate tensors:
  // networks made from one another must not run at the same time (run()
  // waits for its call to finish, so calls one after another are safe), and
  // their memory is that of the largest rather than the sum.
  Network(const Network& other, uint32_t batch);
  ~Network();

  const formats::tflite::Model& model() const { return model_; }
  Layout layout() const { return layout_; }
  uint32_t batch() const { return batch_; }
  // Inputs in the graph's input order, NHWC as TFLite lays them out (batch()
  // images one after the other); returns the outputs in the graph's output
  // order, NHWC as well (empty where not needed). model()'s shapes are the
  // batch's.
  std::vector<std::vector<float>> run(const std::vector<std::vector<float>>& inputs);
  // Multiply-accumulates of one call (convolutions and fully connected layers).
  double macs() const { return macs_; }
  // The most bytes one operator reads and writes in a call (its activations,
  // in the layout they are stored in): how far a batch stays in the CPU's
  // caches from one layer to the next.
  std::size_t largest_layer_bytes() const;
  // Timings of the last run (when the context profiles).
  const Sequence& sequence() const { return seq_; }

 private:
  friend class OperatorRecorder;  // the recorders (operator.hpp) read and define the graph's tensors
  void set_batch();
  void find_needed_operators(const std::vector<std::size_t>& outputs_needed);
  void find_fusions();
  void record();
  void record_op(std::size_t index);
  const Tensor& value(int32_t tensor);                 // device tensor holding tensor's value
  const Tensor& define(int32_t tensor);                // allocates tensor's output storage
  const Tensor& quads(int32_t tensor);                 // its value in C4 (converted once if needed)
  const Tensor& define_quads(int32_t tensor);          // allocates its C4 output storage
  bool may_define_quads(int32_t tensor) const;         // the C4 layout and an image
  void release_after(std::size_t op);                  // hands back what no later operator reads
  const Tensor& nhwc(int32_t tensor, std::vector<const Tensor*>& temporaries);  // row-major view
  const Tensor& constant(std::vector<float> values);
  const Tensor& constant_indices(const std::vector<int32_t>& values);

  // What a network's operators keep across calls and share with the networks
  // of other batch sizes made from it: per operator (and per object the
  // operator makes, in order), its convolution with packed weights, and
  // large constants.
  struct Weights {
    using Key = std::pair<std::size_t, int>;
    std::map<Key, std::unique_ptr<Conv2d>> convs;
    std::map<Key, std::unique_ptr<Conv2dC4>> convs_c4;
    std::map<Key, std::unique_ptr<DepthwiseConvC4>> depthwise_c4;
    std::map<Key, std::unique_ptr<Tensor>> constants;
  };
  Network(Context& context, const Gemm& gemm, formats::tflite::Model model,
          const std::vector<std::size_t>& outputs_needed, Layout layout, uint32_t batch,
          std::shared_ptr<Weights> weights, std::shared_ptr<TensorPool> pool);

  Context& ctx_;
  const Gemm& gemm_;
  formats::tflite::Model model_;
  Layout layout_;
  uint32_t batch_;
  Sequence seq_;
  std::shared_ptr<TensorPool> pool_;  // shared with the networks made from this one
  std::vector<const Tensor*> values_;           // per model tensor, once computed (plain layout)
  std::vector<const Tensor*> quads_;            // per rank-4 model tensor, its C4 value once computed
  std::vector<bool> needed_;                    // per operator: a needed output depends on it
  std::vector<int> last_use_;                   // per model tensor: index of the last operator reading it
  // Epilogue fusions (find_fusions): a CONV_2D whose output only an ADD reads
  // takes the ADD's other operand as its GEMM's residual (add_of_[conv] = the
  // ADD), and one whose output (or whose ADD's) only a per-channel PRELU reads
  // takes PReLU (prelu_of_[conv]); the fused operators are skipped.
  // A PAD of height and width whose output only convolutions read is folded
  // into their padding (pad_of_[conv] = the PAD). A RESIZE_BILINEAR whose
  // output only a 1x1 CONV_2D reads runs after it instead, on the
  // convolution's output (resize_of_[conv] = the RESIZE_BILINEAR): both are
  // linear, so the order does not change the result, and the convolution
  // then works on the smaller image; the resize takes its epilogue.
  std::vector<int> add_of_, prelu_of_, pad_of_, resize_of_;
  std::vector<bool> fused_away_;
  std::vector<bool> outputs_wanted_;            // per graph output
  std::vector<bool> is_output_;                 // per model tensor: a needed graph output
  std::vector<bool> pooled_, quads_pooled_;     // per model tensor: its (C4) storage came from pool_
  std::vector<std::unique_ptr<Tensor>> owned_;  // inputs, outputs, constants of this batch size
  std::vector<std::size_t> outputs_needed_;
  std::shared_ptr<Weights> weights_;
  std::vector<Tensor*> inputs_;
  std::vector<bool> input_quads_;   // per graph input: its tensor holds channel quads
  std::vector<bool> output_nhwc_;   // per graph output: its tensor holds TFLite's order
  std::vector<const Tensor*> outputs_;
  double macs_ = 0;
};

}  // namespace vkm::models::tflite
