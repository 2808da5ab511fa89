"""The Vulkan device through wgpu-py: found once, with a clear error when there is none."""

from __future__ import annotations

import os
import tempfile
from dataclasses import dataclass
from typing import Any

INSTALL_HINT = ("no Vulkan adapter found: install Mesa's CPU Vulkan driver "
                "(apt-get install mesa-vulkan-drivers libvulkan1)")


class DeviceError(RuntimeError):
    """No usable Vulkan device: reported in one line."""


def _quiet_loader() -> None:
    """The Vulkan loader complains on stderr when XDG_RUNTIME_DIR is unset; give it a private one."""
    if os.environ.get("XDG_RUNTIME_DIR") and os.path.isdir(os.environ["XDG_RUNTIME_DIR"]):
        return
    runtime = os.path.join(tempfile.gettempdir(), f"wgshade-runtime-{os.getuid()}")
    os.makedirs(runtime, mode=0o700, exist_ok=True)
    os.environ["XDG_RUNTIME_DIR"] = runtime


@dataclass
class Device:
    """An adapter and device, and what the renderer needs to know of them."""

    adapter: Any
    device: Any
    mappable_storage: bool     # storage buffers can be mapped directly (no copy for readback)
    max_texture_side: int
    max_storage_bytes: int

    @property
    def queue(self) -> Any:
        return self.device.queue

    def describe(self) -> dict[str, str]:
        info = self.adapter.info
        return {
            "adapter": str(info.get("device", "")),
            "driver": str(info.get("description", "")),
            "backend": str(info.get("backend_type", "")),
            "adapter type": str(info.get("adapter_type", "")),
            "largest texture": str(self.max_texture_side),
        }


_shared: Device | None = None
_instance_configured = False


def get_device() -> Device:
    """The process-wide device (created on first use)."""
    global _shared
    if _shared is None:
        _shared = create_device()
    return _shared


def create_device() -> Device:
    _quiet_loader()
    import wgpu
    from wgpu.backends.wgpu_native._ffi import ffi
    from wgpu.backends.wgpu_native.extras import set_instance_extras

    from wgshade import cffi_types

    cffi_types.install(ffi)

    global _instance_configured
    if not _instance_configured:
        # Vulkan only: wgpu would otherwise fall back to an OpenGL adapter, which this renderer
        # does not target. The instance is made once a process, by the first adapter request.
        set_instance_extras(backends=["Vulkan"])
        _instance_configured = True
    try:
        adapter = wgpu.gpu.request_adapter_sync(power_preference="high-performance")
    except Exception:
        raise DeviceError(INSTALL_HINT) from None
    if adapter is None:
        raise DeviceError(INSTALL_HINT)
    wanted = [feature for feature in ("mappable-primary-buffers",) if feature in adapter.features]
    limits = adapter.limits
    try:
        device = adapter.request_device_sync(
            required_features=wanted,
            required_limits={
                "max-storage-buffer-binding-size": limits["max-storage-buffer-binding-size"],
                "max-buffer-size": limits["max-buffer-size"],
                "max-texture-dimension-2d": limits["max-texture-dimension-2d"],
            })
    except Exception as error:
        raise DeviceError(f"the Vulkan adapter refused a device: {error}".splitlines()[0]) from None
    return Device(adapter=adapter, device=device,
                  mappable_storage="mappable-primary-buffers" in wanted,
                  max_texture_side=int(limits["max-texture-dimension-2d"]),
                  max_storage_bytes=int(min(limits["max-storage-buffer-binding-size"],
                                            limits["max-buffer-size"])))
