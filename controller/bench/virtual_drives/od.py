"""Object dictionary of a virtual CiA 402 drive (cyclic synchronous torque)."""
from __future__ import annotations

from canopen import objectdictionary as od

U8, U16, U32 = od.UNSIGNED8, od.UNSIGNED16, od.UNSIGNED32
I8, I16, I32 = od.INTEGER8, od.INTEGER16, od.INTEGER32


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


def drive_dictionary(node_id: int, rated_torque_mNm: int) -> od.ObjectDictionary:
    """The objects NOTES.md lists, plus communication and PDO parameters (4 RPDO/TPDO each)."""
    d = od.ObjectDictionary()
    d.node_id = node_id
    d.add_object(_var(0x1000, 0, "Device type", U32, "ro", 0x00020192))  # CiA 402 servo drive
    d.add_object(_var(0x1001, 0, "Error register", U8, "ro", 0))
    d.add_object(_var(0x1005, 0, "COB-ID SYNC", U32, "rw", 0x80))
    d.add_object(_var(0x1006, 0, "Communication cycle period", U32, "rw", 0))
    d.add_object(_var(0x1017, 0, "Producer heartbeat time", U16, "rw", 0))
    for n in range(4):
        d.add_object(_record(0x1400 + n, f"RPDO{n + 1} communication", [
            ("Highest sub-index", U8, "ro", 2),
            ("COB-ID", U32, "rw", 0x80000000 | (0x200 + 0x100 * n + node_id)),
            ("Transmission type", U8, "rw", 1)]))
        d.add_object(_record(0x1600 + n, f"RPDO{n + 1} mapping",
                             [("Number of entries", U8, "rw", 0)] +
                             [(f"Mapping {i}", U32, "rw", 0) for i in range(1, 9)]))
        d.add_object(_record(0x1800 + n, f"TPDO{n + 1} communication", [
            ("Highest sub-index", U8, "ro", 2),
            ("COB-ID", U32, "rw", 0x80000000 | (0x180 + 0x100 * n + node_id)),
            ("Transmission type", U8, "rw", 1)]))
        d.add_object(_record(0x1A00 + n, f"TPDO{n + 1} mapping",
                             [("Number of entries", U8, "rw", 0)] +
                             [(f"Mapping {i}", U32, "rw", 0) for i in range(1, 9)]))
    d.add_object(_var(0x603F, 0, "Error code", U16, "ro", 0))
    d.add_object(_var(0x6040, 0, "Controlword", U16, "rw", 0))
    d.add_object(_var(0x6041, 0, "Statusword", U16, "ro", 0))
    d.add_object(_var(0x6060, 0, "Modes of operation", I8, "rw", 0))
    d.add_object(_var(0x6061, 0, "Modes of operation display", I8, "ro", 0))
    d.add_object(_var(0x6064, 0, "Position actual value", I32, "ro", 0))
    d.add_object(_var(0x606C, 0, "Velocity actual value", I32, "ro", 0))
    d.add_object(_var(0x6071, 0, "Target torque", I16, "rw", 0))
    d.add_object(_var(0x6072, 0, "Max torque", U16, "rw", 1000))
    d.add_object(_var(0x6076, 0, "Motor rated torque", U32, "ro", rated_torque_mNm))
    d.add_object(_var(0x6077, 0, "Torque actual value", I16, "ro", 0))
    return d
