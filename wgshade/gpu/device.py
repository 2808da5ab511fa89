"""The Vulkan device through wgpu-py: found once, with a clear error when there is none."""

from __future__ import annotations

import os
import tempfile
import threading
from dataclasses import dataclass, field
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
    # WGSL's primitive_index: each pixel's face, for the object and face outputs
    primitive_index: bool = False
    # Held for each frame: the Renderers that share this device (and threads that share a
    # Renderer) take turns, since a frame's buffers are mapped and reused between submits.
    lock: threading.RLock = field(default_factory=threading.RLock, repr=False)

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
_shared_lock = threading.Lock()
_instance_configured = False
# wgpu's adapter types, the most capable first (what power_preference="high-performance" picks).
ADAPTER_PREFERENCE = ("DiscreteGPU", "IntegratedGPU", "VirtualGPU", "CPU", "Unknown")


def get_device() -> Device:
    """The process-wide device (created on first use, by one thread)."""
    global _shared
    with _shared_lock:
        if _shared is None:
            _shared = create_device()
        return _shared


def _ask_for_vulkan_only(set_instance_extras: Any) -> None:
    """Make the process's wgpu instance Vulkan-only, where nothing made it yet: wgpu would
    otherwise also open an OpenGL adapter, which this renderer does not target. Where other
    code in the process (pygfx, a plain wgpu user) made the instance first, it is kept and
    its Vulkan adapter is picked from it: wgpu allows one instance a process."""
    global _instance_configured
    if _instance_configured:
        return
    try:
        set_instance_extras(backends=["Vulkan"])
    except RuntimeError as error:
        if "already exists" not in str(error):
            raise
    _instance_configured = True


def vulkan_adapter(adapters: list[Any]) -> Any:
    """The most capable Vulkan adapter among `adapters`, or None."""
    vulkan = [adapter for adapter in adapters if adapter.info.get("backend_type") == "Vulkan"]
    rank = {kind: index for index, kind in enumerate(ADAPTER_PREFERENCE)}
    vulkan.sort(key=lambda adapter: rank.get(str(adapter.info.get("adapter_type")),
                                            len(rank)))
    return vulkan[0] if vulkan else None


def create_device() -> Device:
    from wgshade.gpu import cffi_types

    _quiet_loader()
    cffi_types.cache_parsed_headers()   # (before wgpu-py's backend parses wgpu.h)
    import wgpu
    from wgpu.backends.wgpu_native._ffi import ffi
    from wgpu.backends.wgpu_native.extras import set_instance_extras

    cffi_types.install(ffi)
    _ask_for_vulkan_only(set_instance_extras)
    try:
        adapters = wgpu.gpu.enumerate_adapters_sync()
    except Exception:
        raise DeviceError(INSTALL_HINT) from None
    adapter = vulkan_adapter(adapters)
    if adapter is None:
        if adapters:
            backends = sorted({str(found.info.get("backend_type")) for found in adapters})
            raise DeviceError(f"no Vulkan adapter among this process's wgpu adapters "
                              f"({', '.join(backends)}): other code made wgpu's instance "
                              "without the Vulkan backend")
        raise DeviceError(INSTALL_HINT)
    wanted = [feature for feature in ("mappable-primary-buffers", "primitive-index")
              if feature in adapter.features]
    limits = adapter.limits
    try:
        device = adapter.request_device_sync(
            required_features=wanted,
            required_limits={
                "max-storage-buffer-binding-size": limits["max-storage-buffer-binding-size"],
                "max-buffer-size": limits["max-buffer-size"],
                "max-texture-dimension-2d": limits["max-texture-dimension-2d"],
                # the trace mode's output pass binds more than WebGPU's default 8
                "max-storage-buffers-per-shader-stage":
                    limits["max-storage-buffers-per-shader-stage"],
            })
    except Exception as error:
        raise DeviceError(f"the Vulkan adapter refused a device: {error}".splitlines()[0]) from None
    return Device(adapter=adapter, device=device,
                  mappable_storage="mappable-primary-buffers" in wanted,
                  primitive_index="primitive-index" in wanted,
                  max_texture_side=int(limits["max-texture-dimension-2d"]),
                  max_storage_bytes=int(min(limits["max-storage-buffer-binding-size"],
                                            limits["max-buffer-size"])))
