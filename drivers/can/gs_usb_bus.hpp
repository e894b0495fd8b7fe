#pragma once
// gs_usb / candleLight USB-CAN adapters driven from userspace with libusb-1.0 (for systems where
// the in-kernel gs_usb driver is unavailable; with it, use socketcan:canN instead).
// Open: first adapter matching a known VID:PID (1d50:606f, 1209:2323, 1cd2:606f, 16d0:10b8)
// and, when given, the USB serial number. Init: HOST_FORMAT 0x0000beef -> DEVICE_CONFIG ->
// BT_CONST -> BITTIMING (computed for `bitrate` from fclk_can, sample point ~87.5 %) ->
// MODE START. TX: 20-byte host frames on bulk OUT 0x02 from a pool of preallocated async
// transfers (echo_id = slot), freed when the device echoes them on IN; RX: preallocated async
// transfers on bulk IN 0x81 (echo_id 0xFFFFFFFF = received frame). Events are pumped
// (zero timeout) from send()/receive(), i.e. in the CAN thread.
// Not verified on hardware: no adapter on the development machine, where the constructor
// throws "gs_usb: no device found ...". Note libusb's usbfs backend allocates URB bookkeeping
// inside libusb_submit_transfer (C malloc), so this backend is not strictly allocation-free.
#include "drivers/can/can_bus.hpp"

#include <cstdint>
#include <memory>
#include <string>

namespace galibr::drivers::can {

struct GsUsbBitTiming {
  std::uint32_t prop_seg = 0, phase_seg1 = 0, phase_seg2 = 0, sjw = 1, brp = 1;
};
// Bit timing for `bitrate` given the device's CAN clock and limits (BT_CONST); false when no
// combination reaches the bitrate exactly.
bool gs_usb_bit_timing(std::uint32_t fclk_hz, std::uint32_t bitrate, std::uint32_t tseg1_max,
                       std::uint32_t tseg2_max, std::uint32_t brp_max, GsUsbBitTiming* out);

class GsUsbBus : public CanBus {
 public:
  // serial: "" = first matching adapter. Throws std::runtime_error when nothing is found or the
  // device refuses the configuration.
  GsUsbBus(const std::string& serial, std::uint32_t bitrate, std::uint8_t channel = 0);
  ~GsUsbBus() override;
  GsUsbBus(const GsUsbBus&) = delete;
  GsUsbBus& operator=(const GsUsbBus&) = delete;

  const std::string& describe() const override { return description_; }
  bool send(const CanFrame& frame) override;
  int receive(CanFrame* out, int max) override;
  CanBusStats stats() const override { return stats_; }

  struct Impl;

 private:
  std::unique_ptr<Impl> impl_;
  std::string description_;
  CanBusStats stats_;
};

}  // namespace galibr::drivers::can
