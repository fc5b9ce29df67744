"""Object dictionary of a virtual CiA 402 drive (cyclic synchronous torque), with the defaults
a real drive ships with: identity, default PDOs valid at boot (asynchronous, CiA 402's
predefined mapping), a heartbeat consumer entry, the fault reactions and the unit objects."""
from __future__ import annotations

from canopen import objectdictionary as od

from .profiles import Profile

U8, U16, U32 = od.UNSIGNED8, od.UNSIGNED16, od.UNSIGNED32
I8, I16, I32 = od.INTEGER8, od.INTEGER16, od.INTEGER32

# CiA 402's predefined PDO mapping (what a drive ships with): valid, asynchronous (255)
DEFAULT_RPDO_MAP = ([0x60400010], [0x60400010, 0x60600008], [0x60400010, 0x607A0020],
                    [0x60400010, 0x60FF0020])
DEFAULT_TPDO_MAP = ([0x60410010], [0x60410010, 0x60610008], [0x60410010, 0x60640020],
                    [0x60410010, 0x606C0020])


def _var(index: int, sub: int, name: str, dtype: int, access: str, default: int) -> od.ODVariable:
    v = od.ODVariable(name, index, sub)
    v.data_type = dtype
    v.access_type = access
    v.default = default
    return v


def _record(index: int, name: str, members: list[tuple[str, int, str, int]]) -> od.ODRecord:
    r = od.ODRecord(name, index)
    for sub, (mname, dtype, access, default) in enumerate(members):
        r.add_member(_var(index, sub, mname, dtype, access, default))
    return r


def _pdo_comm(index: int, name: str, cob: int) -> od.ODRecord:
    return _record(index, name, [
        ("Highest sub-index", U8, "ro", 5), ("COB-ID", U32, "rw", cob), ("Transmission type", U8, "rw", 255),
        ("Inhibit time", U16, "rw", 0), ("Reserved", U8, "rw", 0), ("Event timer", U16, "rw", 0)])


def _pdo_map(index: int, name: str, entries: list[int]) -> od.ODRecord:
    r = _record(index, name, [("Number of entries", U8, "rw", len(entries))] +
                [(f"Mapping {i}", U32, "rw", entries[i - 1] if i <= len(entries) else 0)
                 for i in range(1, 9)])
    return r


def drive_dictionary(node_id: int, profile: Profile, aux_encoder: bool = False) -> od.ObjectDictionary:
    """The objects NOTES.md lists, communication and PDO parameters (4 RPDO/TPDO each, valid at
    boot), identity, heartbeat consumer, fault reactions, units, and one vendor object; with
    aux_encoder the additional position actual value 0x60E4:1 (an encoder on the auxiliary input)."""
    d = od.ObjectDictionary()
    d.node_id = node_id
    d.add_object(_var(0x1000, 0, "Device type", U32, "ro", profile.device_type))
    d.add_object(_var(0x1001, 0, "Error register", U8, "ro", 0))
    d.add_object(_var(0x1005, 0, "COB-ID SYNC", U32, "rw", 0x80))
    d.add_object(_var(0x1006, 0, "Communication cycle period", U32, "rw", 0))
    d.add_object(_var(0x1007, 0, "Synchronous window length", U32, "rw", 0))
    consumer = od.ODArray("Consumer heartbeat time", 0x1016)
    consumer.add_member(_var(0x1016, 0, "Number of entries", U8, "ro", 1))
    consumer.add_member(_var(0x1016, 1, "Consumer heartbeat time 1", U32, "rw", 0))
    d.add_object(consumer)
    d.add_object(_var(0x1017, 0, "Producer heartbeat time", U16, "rw", 0))
    d.add_object(_record(0x1018, "Identity", [
        ("Highest sub-index", U8, "ro", 4), ("Vendor-ID", U32, "ro", profile.vendor_id),
        ("Product code", U32, "ro", profile.product_code), ("Revision number", U32, "ro", profile.revision),
        ("Serial number", U32, "ro", 1000 + node_id)]))
    for n in range(4):
        d.add_object(_pdo_comm(0x1400 + n, f"RPDO{n + 1} communication", 0x200 + 0x100 * n + node_id))
        d.add_object(_pdo_map(0x1600 + n, f"RPDO{n + 1} mapping", DEFAULT_RPDO_MAP[n]))
        d.add_object(_pdo_comm(0x1800 + n, f"TPDO{n + 1} communication", 0x180 + 0x100 * n + node_id))
        d.add_object(_pdo_map(0x1A00 + n, f"TPDO{n + 1} mapping", DEFAULT_TPDO_MAP[n]))
    d.add_object(_var(0x2000, 0, "Motor data (vendor)", U32, "rw", 0))
    d.add_object(_var(0x603F, 0, "Error code", U16, "ro", 0))
    d.add_object(_var(0x6007, 0, "Abort connection option code", I16, "rw", 1))
    d.add_object(_var(0x6040, 0, "Controlword", U16, "rw", 0))
    d.add_object(_var(0x6041, 0, "Statusword", U16, "ro", 0))
    d.add_object(_var(0x605A, 0, "Quick stop option code", I16, "rw", 2))
    d.add_object(_var(0x6060, 0, "Modes of operation", I8, "rw", 0))
    d.add_object(_var(0x6061, 0, "Modes of operation display", I8, "ro", 0))
    d.add_object(_var(0x6064, 0, "Position actual value", I32, "ro", 0))
    d.add_object(_var(0x606C, 0, "Velocity actual value", I32, "ro", 0))
    d.add_object(_var(0x6071, 0, "Target torque", I16, "rw", 0))
    d.add_object(_var(0x6072, 0, "Max torque", U16, "rw", 1000))
    d.add_object(_var(0x6076, 0, "Motor rated torque", U32, "ro", profile.rated_raw))
    d.add_object(_var(0x6077, 0, "Torque actual value", I16, "ro", 0))
    d.add_object(_var(0x607A, 0, "Target position", I32, "rw", 0))
    d.add_object(_var(0x607C, 0, "Home offset", I32, "rw", 0))
    d.add_object(_var(0x6098, 0, "Homing method", I8, "rw", 0))
    d.add_object(_var(0x60FF, 0, "Target velocity", I32, "rw", 0))
    if profile.encoder_res:
        d.add_object(_record(0x608F, "Position encoder resolution", [
            ("Highest sub-index", U8, "ro", 2), ("Encoder increments", U32, "ro", profile.counts),
            ("Motor revolutions", U32, "ro", 1)]))
    if profile.velocity_si is not None:
        d.add_object(_var(0x60A9, 0, "SI unit velocity", U32, "rw", profile.velocity_si))
    ip = _record(0x60C2, "Interpolation time period", [
        ("Highest sub-index", U8, "ro", 2), ("Interpolation time period value", U8, "rw", 1),
        ("Interpolation time index", I8, "rw", -3)])
    d.add_object(ip)
    if aux_encoder:
        aux = od.ODArray("Additional position actual value", 0x60E4)
        aux.add_member(_var(0x60E4, 0, "Highest sub-index supported", U8, "ro", 1))
        aux.add_member(_var(0x60E4, 1, "1st additional position actual value", I32, "ro", 0))
        d.add_object(aux)
    return d
