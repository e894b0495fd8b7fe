#include "drivers/can/gs_usb_bus.hpp"

#include "rt/spsc_ring.hpp"

#include <libusb-1.0/libusb.h>

#include <array>
#include <cstring>
#include <stdexcept>

namespace galibr::drivers::can {
namespace {

constexpr std::uint8_t kReqHostFormat = 0, kReqBitTiming = 1, kReqMode = 2, kReqBtConst = 4,
                       kReqDeviceConfig = 5;
constexpr std::uint8_t kEndpointIn = 0x81, kEndpointOut = 0x02;
constexpr std::uint8_t kOutVendor = 0x41, kInVendor = 0xC1;  // vendor, recipient interface
constexpr std::uint32_t kModeReset = 0, kModeStart = 1;
constexpr std::uint32_t kRxEchoId = 0xFFFFFFFFu;
constexpr int kHostFrameSize = 20;    // classic frame, no hardware timestamp
constexpr int kRxBufferSize = 24;     // room for a timestamped frame
constexpr int kTxSlots = 8, kRxSlots = 4;

struct KnownDevice {
  std::uint16_t vid, pid;
};
constexpr KnownDevice kDevices[] = {{0x1d50, 0x606f}, {0x1209, 0x2323}, {0x1cd2, 0x606f}, {0x16d0, 0x10b8}};

void put_u32(std::uint8_t* p, std::uint32_t v) {
  for (int i = 0; i < 4; ++i) p[i] = static_cast<std::uint8_t>(v >> (8 * i));
}
std::uint32_t get_u32(const std::uint8_t* p) {
  return static_cast<std::uint32_t>(p[0]) | (static_cast<std::uint32_t>(p[1]) << 8) |
         (static_cast<std::uint32_t>(p[2]) << 16) | (static_cast<std::uint32_t>(p[3]) << 24);
}

}  // namespace

bool gs_usb_bit_timing(std::uint32_t fclk_hz, std::uint32_t bitrate, std::uint32_t tseg1_max,
                       std::uint32_t tseg2_max, std::uint32_t brp_max, GsUsbBitTiming* out) {
  if (bitrate == 0 || fclk_hz == 0) return false;
  // Prefer many time quanta (8..25) with the sample point closest to 87.5 %.
  bool found = false;
  double best_err = 1e9;
  for (std::uint32_t tq = 25; tq >= 8; --tq) {
    if (fclk_hz % (bitrate * tq) != 0) continue;
    const std::uint32_t brp = fclk_hz / (bitrate * tq);
    if (brp < 1 || brp > brp_max) continue;
    // tq = 1 (sync) + tseg1 + tseg2
    std::uint32_t tseg1 = static_cast<std::uint32_t>(0.875 * tq + 0.5) - 1;
    if (tseg1 > tseg1_max) tseg1 = tseg1_max;
    const std::uint32_t tseg2 = tq - 1 - tseg1;
    if (tseg2 < 1 || tseg2 > tseg2_max) continue;
    const double sp = static_cast<double>(1 + tseg1) / tq;
    const double err = sp > 0.875 ? sp - 0.875 : 0.875 - sp;
    if (err < best_err) {
      best_err = err;
      out->prop_seg = 1;
      out->phase_seg1 = tseg1 - 1;
      out->phase_seg2 = tseg2;
      out->sjw = 1;
      out->brp = brp;
      found = true;
    }
  }
  return found;
}

struct GsUsbBus::Impl {
  libusb_context* ctx = nullptr;
  libusb_device_handle* handle = nullptr;
  std::uint8_t channel = 0;
  bool claimed = false;
  std::array<libusb_transfer*, kTxSlots> tx{};
  std::array<std::array<std::uint8_t, kHostFrameSize>, kTxSlots> tx_buf{};
  std::array<bool, kTxSlots> tx_busy{};
  std::array<libusb_transfer*, kRxSlots> rx{};
  std::array<std::array<std::uint8_t, kRxBufferSize>, kRxSlots> rx_buf{};
  rt::SpscRing<CanFrame> received{64};  // filled by callbacks (same thread), drained by receive()
  bool device_gone = false;
  CanBusStats* stats = nullptr;

  static void LIBUSB_CALL on_rx(libusb_transfer* t) {
    auto* self = static_cast<Impl*>(t->user_data);
    if (t->status == LIBUSB_TRANSFER_COMPLETED && t->actual_length >= kHostFrameSize) {
      const std::uint8_t* b = t->buffer;
      const std::uint32_t echo = get_u32(b);
      if (echo == kRxEchoId) {
        CanFrame f;
        f.can_id = get_u32(b + 4);
        f.len = b[8] > 8 ? 8 : b[8];
        std::memcpy(f.data, b + 12, f.len);
        if (b[10] & 0x01) ++self->stats->rx_dropped;  // device RX overflow flag
        if (f.error()) account_error_frame(f, &self->stats->errors);
        else if (!self->received.try_push(f)) ++self->stats->rx_dropped;
      } else if (echo < kTxSlots) {
        self->tx_busy[echo] = false;  // TX confirmation
      }
    } else if (t->status == LIBUSB_TRANSFER_NO_DEVICE) {
      self->device_gone = true;
      return;
    } else if (t->status == LIBUSB_TRANSFER_CANCELLED) {
      return;
    }
    if (!self->device_gone && libusb_submit_transfer(t) != 0) self->device_gone = true;
  }

  static void LIBUSB_CALL on_tx(libusb_transfer* t) {
    auto* self = static_cast<Impl*>(t->user_data);
    if (t->status != LIBUSB_TRANSFER_COMPLETED) {
      const std::uint32_t slot = get_u32(t->buffer);
      if (slot < kTxSlots) self->tx_busy[slot] = false;
      ++self->stats->tx_dropped;
      if (t->status == LIBUSB_TRANSFER_NO_DEVICE) self->device_gone = true;
    }
  }

  void pump() {
    timeval zero{0, 0};
    libusb_handle_events_timeout_completed(ctx, &zero, nullptr);
  }

  void control_out(std::uint8_t request, std::uint16_t value, std::uint16_t index, std::uint8_t* data,
                   std::uint16_t len, const char* what) {
    const int rc = libusb_control_transfer(handle, kOutVendor, request, value, index, data, len, 1000);
    if (rc != len) throw std::runtime_error(std::string("gs_usb: ") + what + " failed: " + libusb_error_name(rc));
  }
  void control_in(std::uint8_t request, std::uint16_t value, std::uint16_t index, std::uint8_t* data,
                  std::uint16_t len, const char* what) {
    const int rc = libusb_control_transfer(handle, kInVendor, request, value, index, data, len, 1000);
    if (rc != len) throw std::runtime_error(std::string("gs_usb: ") + what + " failed: " + libusb_error_name(rc));
  }

  ~Impl() {
    if (handle) {
      for (auto* t : rx)
        if (t) libusb_cancel_transfer(t);
      for (auto* t : tx)
        if (t) libusb_cancel_transfer(t);
      for (int i = 0; i < 20; ++i) pump();
      std::uint8_t mode[8];
      put_u32(mode, kModeReset);
      put_u32(mode + 4, 0);
      libusb_control_transfer(handle, kOutVendor, kReqMode, channel, 0, mode, 8, 200);
      if (claimed) libusb_release_interface(handle, 0);
      libusb_close(handle);
    }
    for (auto* t : rx)
      if (t) libusb_free_transfer(t);
    for (auto* t : tx)
      if (t) libusb_free_transfer(t);
    if (ctx) libusb_exit(ctx);
  }
};

GsUsbBus::GsUsbBus(const std::string& serial, std::uint32_t bitrate, std::uint8_t channel)
    : impl_(std::make_unique<Impl>()),
      description_("gs_usb" + (serial.empty() ? std::string() : ":" + serial)) {
  Impl& d = *impl_;
  d.channel = channel;
  d.stats = &stats_;
  if (const int rc = libusb_init(&d.ctx); rc != 0)
    throw std::runtime_error(std::string("gs_usb: libusb_init failed: ") + libusb_error_name(rc));
  libusb_device** list = nullptr;
  const ssize_t count = libusb_get_device_list(d.ctx, &list);
  std::string seen;
  for (ssize_t i = 0; i < count && !d.handle; ++i) {
    libusb_device_descriptor desc{};
    if (libusb_get_device_descriptor(list[i], &desc) != 0) continue;
    bool known = false;
    for (const auto& k : kDevices) known = known || (desc.idVendor == k.vid && desc.idProduct == k.pid);
    if (!known) continue;
    libusb_device_handle* h = nullptr;
    if (libusb_open(list[i], &h) != 0) continue;
    unsigned char sn[128] = {};
    if (desc.iSerialNumber) libusb_get_string_descriptor_ascii(h, desc.iSerialNumber, sn, sizeof sn - 1);
    const std::string this_serial(reinterpret_cast<char*>(sn));
    if (serial.empty() || serial == this_serial) d.handle = h;
    else {
      seen += " " + this_serial;
      libusb_close(h);
    }
  }
  if (list) libusb_free_device_list(list, 1);
  if (!d.handle) {
    throw std::runtime_error("gs_usb: no device found (looked for 1d50:606f, 1209:2323, 1cd2:606f, 16d0:10b8" +
                             (serial.empty() ? std::string() : " with serial " + serial) + ")" +
                             (seen.empty() ? std::string() : "; other serials:" + seen));
  }
  libusb_set_auto_detach_kernel_driver(d.handle, 1);
  if (const int rc = libusb_claim_interface(d.handle, 0); rc != 0)
    throw std::runtime_error(std::string("gs_usb: claim interface 0 failed: ") + libusb_error_name(rc));
  d.claimed = true;

  std::uint8_t buf[40] = {};
  put_u32(buf, 0x0000beef);
  d.control_out(kReqHostFormat, 1, 0, buf, 4, "HOST_FORMAT");
  d.control_in(kReqDeviceConfig, 1, 0, buf, 12, "DEVICE_CONFIG");
  const int channels = buf[3] + 1;
  if (channel >= channels) throw std::runtime_error("gs_usb: channel " + std::to_string(channel) + " not present");
  d.control_in(kReqBtConst, channel, 0, buf, 40, "BT_CONST");
  const std::uint32_t fclk = get_u32(buf + 4), tseg1_max = get_u32(buf + 12), tseg2_max = get_u32(buf + 20),
                      brp_max = get_u32(buf + 32);
  GsUsbBitTiming bt;
  if (!gs_usb_bit_timing(fclk, bitrate, tseg1_max, tseg2_max, brp_max, &bt))
    throw std::runtime_error("gs_usb: no bit timing for " + std::to_string(bitrate) + " bit/s at fclk " +
                             std::to_string(fclk));
  put_u32(buf, bt.prop_seg);
  put_u32(buf + 4, bt.phase_seg1);
  put_u32(buf + 8, bt.phase_seg2);
  put_u32(buf + 12, bt.sjw);
  put_u32(buf + 16, bt.brp);
  d.control_out(kReqBitTiming, channel, 0, buf, 20, "BITTIMING");
  put_u32(buf, kModeStart);
  put_u32(buf + 4, 0);  // no optional features requested
  d.control_out(kReqMode, channel, 0, buf, 8, "MODE START");

  for (int i = 0; i < kRxSlots; ++i) {
    d.rx[i] = libusb_alloc_transfer(0);
    libusb_fill_bulk_transfer(d.rx[i], d.handle, kEndpointIn, d.rx_buf[i].data(), kRxBufferSize, &Impl::on_rx,
                              &d, 0);
    if (libusb_submit_transfer(d.rx[i]) != 0) throw std::runtime_error("gs_usb: cannot submit RX transfer");
  }
  for (int i = 0; i < kTxSlots; ++i) d.tx[i] = libusb_alloc_transfer(0);
}

GsUsbBus::~GsUsbBus() = default;

bool GsUsbBus::send(const CanFrame& frame) {
  Impl& d = *impl_;
  d.pump();
  if (d.device_gone) {
    ++stats_.tx_dropped;
    return false;
  }
  for (int slot = 0; slot < kTxSlots; ++slot) {
    if (d.tx_busy[slot]) continue;
    std::uint8_t* b = d.tx_buf[slot].data();
    std::memset(b, 0, kHostFrameSize);
    put_u32(b, static_cast<std::uint32_t>(slot));
    put_u32(b + 4, frame.can_id);
    b[8] = frame.len > 8 ? 8 : frame.len;
    b[9] = d.channel;
    std::memcpy(b + 12, frame.data, b[8]);
    libusb_fill_bulk_transfer(d.tx[slot], d.handle, kEndpointOut, b, kHostFrameSize, &Impl::on_tx, &d, 100);
    d.tx_busy[slot] = true;
    if (libusb_submit_transfer(d.tx[slot]) != 0) {
      d.tx_busy[slot] = false;
      ++stats_.tx_dropped;
      return false;
    }
    ++stats_.tx_frames;
    return true;
  }
  ++stats_.tx_dropped;  // all slots awaiting their echo
  return false;
}

int GsUsbBus::receive(CanFrame* out, int max) {
  Impl& d = *impl_;
  d.pump();
  int n = 0;
  while (n < max && d.received.try_pop(&out[n])) {
    ++n;
    ++stats_.rx_frames;
  }
  return n;
}

}  // namespace galibr::drivers::can
