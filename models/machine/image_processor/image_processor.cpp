#include "machine/image_processor/image_processor.hpp"

#include "machine/central_bus/central_bus.hpp"

#include "machine/central_processor/central_processor.hpp"

namespace div2a::machine {

namespace {
vp::VoxelProcessorParams vp_params(const MachineParams& p, int index) {
  vp::VoxelProcessorParams q = p.vp;
  q.processor = index;
  return q;
}
}  // namespace

ImageProcessor::ImageProcessor(sc_core::sc_module_name name, int index, const MachineParams& params, const Geometry& geometry,
                               const sc_core::sc_event& start, Checks& checks, Netlist& netlist)
    : sc_core::sc_module(name),
      tSocketLoad("tSocketLoad"),
      voxel_processor("voxel_processor", vp_params(params, index)),
      ray_tracing_processor_("ray_tracing_processor", index, params, geometry, stats_, start),
      io_processor_("io_processor", index, geometry.p, params.link, params.io, checks) {
  tSocketLoad.register_b_transport(this, &ImageProcessor::load);
  RayTracingProcessor& r = ray_tracing_processor_;
  bind(netlist, r.iSocketP0, voxel_processor.tSocketP0);
  bind(netlist, r.iSocketP1, voxel_processor.tSocketP1);
  bind(netlist, r.iSocketRing, io_processor_.tSocketDsp);
  bind(netlist, io_processor_.iSocketDsp, r.tSocketRing);
  r.on_start = [this] { voxel_processor.align_clock_to_now(); };
  r.enable_fast_polls(&voxel_processor, true);
}

// Loading (2.3): every voxel processor is shown the whole volume and keeps what its subcubes and
// their replicated shell need (3.8). Each burst is one row of the volume, a 32-bit word per voxel
// (value and segment, central_processor.hpp); its words go to the voxel processor's store path as
// they come, in the broadcast's order, which is the stores' (store_row performs each store's
// stages 2-4, tested equal to running every store through the pipeline).
void ImageProcessor::load(tlm::tlm_generic_payload& t, sc_core::sc_time&) {
  const VolumeBurst* b = t.get_extension<VolumeBurst>();
  if (!b || b->clen < 1) {  // not a burst of the volume
    t.set_response_status(tlm::TLM_GENERIC_ERROR_RESPONSE);
    return;
  }
  // The rows come in order, each a word a voxel at its place in the broadcast's range.
  const int clen = b->clen;
  const std::uint64_t address = kBroadcastBase + 4 * b->row * static_cast<std::uint64_t>(clen);
  if (!accept(t, Accepts{tlm::TLM_WRITE_COMMAND, 4u * static_cast<unsigned>(clen), address, address + 1})) return;
  if (b->row != bursts_) {
    t.set_response_status(tlm::TLM_ADDRESS_ERROR_RESPONSE);
    return;
  }
  const std::uint32_t* words = reinterpret_cast<const std::uint32_t*>(t.get_data_ptr());
  load_cycles_ += voxel_processor.store_row(static_cast<int>(b->row % static_cast<std::uint64_t>(clen)),
                                            static_cast<int>(b->row / static_cast<std::uint64_t>(clen)), words, clen);
  ++bursts_;
  t.set_response_status(tlm::TLM_OK_RESPONSE);
}

}  // namespace div2a::machine
