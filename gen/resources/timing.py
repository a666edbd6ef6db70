"""Logic depth and Fmax estimate of a flattened, synthesised netlist.

A static timing walk over the Yosys JSON netlist with per-element delays
(:class:`DelayModel`, assumptions, not sign-off): register-to-register paths,
the slowest one reported cell by cell.
"""

from __future__ import annotations

import re
from dataclasses import dataclass, field

from .devices import device_for_family

__all__ = ["DelayModel", "DELAY_MODELS", "LogicDepth", "logic_depth"]


@dataclass(frozen=True)
class DelayModel:
    """Per-element delays (ns) of the Fmax estimate. These are assumptions, not sign-off.

    A register-to-register path costs ``t_cko`` + the sum over its cells + one
    ``t_net`` per general-routing hop + ``t_setup``.  A LUT level therefore
    costs ``t_lut + t_net``; carry and wide-mux cells sit on dedicated wires in
    the slice and cost no ``t_net``.

    Attributes
    ----------
    name : str
        What the figures describe.
    t_cko, t_setup : float
        Flip-flop clock-to-out and setup.
    t_lut : float
        LUT (and LUT-RAM / SRL read) input to output.
    t_net : float
        One general-routing hop (the assumed average routed net).
    t_muxf : float
        MUXF5..MUXF8 input to output.
    t_carry_in : float
        Entering a carry chain (MUXCY S/DI, CARRY4 S/DI to an output).
    t_carry_bit : float
        Carry propagation per MUXCY, or per CARRY4 (CI to CO).
    t_xor : float
        XORCY input to output.
    t_bram_cko, t_bram_setup : float
        Block-RAM clock-to-out and input setup.
    t_mult : float
        Combinational hard multiplier (MULT18X18, an unregistered DSP48) input to output.
    t_dsp_cko, t_dsp_setup : float
        Registered multiplier or DSP clock-to-out and setup.
    source : str
        Where the magnitudes come from.
    """

    name: str
    t_cko: float
    t_setup: float
    t_lut: float
    t_net: float
    t_muxf: float
    t_carry_in: float
    t_carry_bit: float
    t_xor: float
    t_bram_cko: float
    t_bram_setup: float
    t_mult: float
    t_dsp_cko: float
    t_dsp_setup: float
    source: str

    @property
    def t_level(self):
        """Delay of one LUT level: LUT plus one routed net."""
        return self.t_lut + self.t_net

    def as_dict(self):
        """Return the model as a JSON-serialisable dict."""
        out = {k: getattr(self, k) for k in self.__dataclass_fields__}
        out["t_level"] = round(self.t_level, 6)
        return out


DELAY_MODELS = {
    "xc2v": DelayModel(
        name="Virtex-II, speed grade -5 magnitudes (assumed)",
        t_cko=0.45, t_setup=0.40, t_lut=0.45, t_net=0.80, t_muxf=0.35, t_carry_in=0.60,
        t_carry_bit=0.06, t_xor=0.40, t_bram_cko=2.60, t_bram_setup=0.40, t_mult=4.90,
        t_dsp_cko=1.00, t_dsp_setup=1.50,
        source=("Magnitudes of the Virtex-II CLB, block-RAM and multiplier switching tables "
                "(DS031 Module 3) with 0.8 ns per routed net assumed for a device 56% full; "
                "an estimate to be replaced by ISE/trce timing"),
    ),
    "xc7": DelayModel(
        name="Virtex-7, speed grade -1 magnitudes (assumed)",
        t_cko=0.35, t_setup=0.05, t_lut=0.12, t_net=0.45, t_muxf=0.30, t_carry_in=0.40,
        t_carry_bit=0.12, t_xor=0.40, t_bram_cko=1.80, t_bram_setup=0.50, t_mult=3.00,
        t_dsp_cko=0.50, t_dsp_setup=0.60,
        source=("Magnitudes of the 7-series CLB, block-RAM and DSP48E1 switching tables "
                "(DS183) with 0.45 ns per routed net assumed; an estimate to be replaced by "
                "Vivado timing"),
    ),
}


@dataclass
class LogicDepth:
    """Longest combinational paths of a synthesised, flattened netlist.

    Attributes
    ----------
    lut_levels : int
        Most LUTs on any register-to-register path (inputs and outputs of the
        unit are taken as registered in the host).
    critical_ns : float
        Delay of the slowest path under the :class:`DelayModel`.
    critical_lut_levels : int
        LUTs on that slowest path.
    critical_cells : list of str
        Cell types along the slowest path, start to end.
    critical_from, critical_to : str
        The nets (public names where the netlist has one) where it starts and ends.
    fmax_mhz : float
        ``1000 / critical_ns``.
    model : DelayModel
        The delays used.
    cells_on_longest : int
        Most combinational cells (of any type) on one path, to compare with
        Yosys ``ltp``.
    ltp_cells : int or None
        Yosys ``ltp`` over the LUT, MUXF and carry cells (set by :func:`synthesize`).
    unmodelled : dict of str to int
        Cell types the analysis does not know, treated as registers.
    """

    lut_levels: int
    critical_ns: float
    critical_lut_levels: int
    critical_cells: list
    critical_from: str
    critical_to: str
    fmax_mhz: float
    model: DelayModel
    cells_on_longest: int
    unmodelled: dict = field(default_factory=dict)
    ltp_cells: int | None = None

    def as_dict(self):
        """Return the depth as a JSON-serialisable dict."""
        return {"lut_levels": self.lut_levels, "critical_ns": round(self.critical_ns, 3),
                "critical_lut_levels": self.critical_lut_levels,
                "critical_cells": list(self.critical_cells), "critical_from": self.critical_from,
                "critical_to": self.critical_to, "fmax_mhz": round(self.fmax_mhz, 1),
                "cells_on_longest": self.cells_on_longest, "ltp_cells": self.ltp_cells,
                "unmodelled": dict(self.unmodelled),
                "model": self.model.as_dict()}


def _dedicated(driver_type, wire):
    """Whether a connection uses a slice's dedicated wires (no general-routing delay).

    ``wire`` is the class of the sink pin: ``"lut"`` (fed by its own slice's LUT:
    MUXCY/XORCY/CARRY4 select and data), ``"carry"`` (carry in: from the carry cell
    below), ``"muxf<n>"`` (wide-mux data: from the LUTs or the narrower MUXF
    below), ``"ff"`` (flip-flop D: from its own slice's logic) or None (routed).
    """
    driver_type = driver_type or ""
    if wire is None:
        return False
    if wire == "lut":
        return driver_type.startswith("LUT")
    if wire == "carry":
        return bool(re.fullmatch(r"MUXCY\w*|CARRY[48]", driver_type))
    if wire == "ff":
        return bool(re.fullmatch(r"LUT\w+|MUXF\w+|XORCY|CARRY[48]", driver_type))
    if wire.startswith("muxf"):
        d = re.fullmatch(r"MUXF([5-9])\w*", driver_type)
        return driver_type.startswith("LUT") or (d is not None and d.group(1) < wire[4])
    raise ValueError(f"wire class must be lut, carry, ff, muxf<n> or None, got {wire!r}")


def _is_clock_pin(port):
    """Clock pins of sequential cells start and end no data path."""
    return port in ("C", "WCLK", "RDCLK", "WRCLK") or port.startswith("CLK")


def _timing_arcs(cell_type, params, ports, model):
    """Describe a cell for the timing analysis.

    Returns ``(kind, arcs, launch, capture)``: ``kind`` is ``"comb"``, ``"seq"``,
    ``"pass"`` (ignored) or ``"unknown"``; ``arcs`` maps an output port to a list
    of ``(input port, delay, lut levels, wire class)`` (see :func:`_dedicated`); ``launch`` is the
    clock-to-out of outputs that start paths, ``capture`` the setup of inputs
    that end them (``None`` where the cell launches or captures nothing).
    """
    inputs = [p for p, d in ports.items() if d == "input"]
    outputs = [p for p, d in ports.items() if d == "output"]
    m = model
    if cell_type in ("BUFG", "$scopeinfo"):
        return "pass", {}, None, None
    if re.fullmatch(r"LUT[1-6](_L|_D)?|INV", cell_type):
        return "comb", {o: [(i, m.t_lut, 1, None) for i in inputs] for o in outputs}, None, None
    if re.fullmatch(r"MUXF[5-9](_L|_D)?", cell_type):
        wire = f"muxf{cell_type[4]}"
        arcs = [(i, m.t_muxf, 0, wire if i in ("I0", "I1") else None) for i in inputs]
        return "comb", {o: arcs for o in outputs}, None, None
    if cell_type.startswith("MUXCY"):
        arcs = [("CI", m.t_carry_bit, 0, "carry"), ("S", m.t_carry_in, 0, "lut"),
                ("DI", m.t_carry_in, 0, None)]
        return "comb", {o: arcs for o in outputs}, None, None
    if cell_type == "XORCY":
        return "comb", {"O": [("CI", m.t_xor, 0, "carry"), ("LI", m.t_xor, 0, "lut")]}, None, None
    if cell_type == "MULT_AND":
        return "comb", {"LO": [(i, m.t_lut, 0, None) for i in inputs]}, None, None
    if cell_type in ("CARRY4", "CARRY8"):
        arcs = [("CI", m.t_carry_bit, 0, "carry"), ("CYINIT", m.t_carry_in, 0, None),
                ("S", m.t_carry_in, 0, "lut"), ("DI", m.t_carry_in, 0, "lut")]
        return "comb", {o: arcs for o in outputs}, None, None
    if re.fullmatch(r"FD\w*|LD\w*", cell_type):
        return "seq", {}, m.t_cko, m.t_setup
    if cell_type.startswith("RAMB") or cell_type.startswith("FIFO"):
        return "seq", {}, m.t_bram_cko, m.t_bram_setup
    if cell_type == "MULT18X18":
        return "comb", {o: [(i, m.t_mult, 0, None) for i in inputs] for o in outputs}, None, None
    if cell_type.startswith("MULT18X18") or cell_type.startswith("DSP48"):
        registered = any(_param_int(params.get(p, 0)) for p in ("MREG", "PREG"))
        if cell_type.startswith("MULT18X18") or registered:
            return "seq", {}, m.t_dsp_cko, m.t_dsp_setup
        arcs = [(i, m.t_mult, 0, None) for i in inputs if not i.startswith("CLK")]
        return "comb", {o: arcs for o in outputs}, None, None
    if cell_type.startswith("RAM") or cell_type.startswith("SRL"):
        # distributed RAM / SRL: synchronous write, asynchronous read by address
        addr = [i for i in inputs if re.fullmatch(r"A\d*|ADDR\w*|DPRA\d*|RADR\w*", i)]
        return "seq", {o: [(i, m.t_lut, 1, None) for i in addr] for o in outputs}, m.t_cko, m.t_setup
    return "unknown", {}, m.t_cko, m.t_setup


def _param_int(value):
    """Yosys JSON gives parameters as ints or binary strings."""
    if isinstance(value, int):
        return value
    try:
        return int(str(value), 2)
    except ValueError:
        return 0


def _top_module(netlist, top):
    """The top module of a netlist: the named one, else the one with the ``top`` attribute."""
    modules = netlist.get("modules", {})
    if top is None:
        tops = [n for n, mod in modules.items() if _param_int(mod.get("attributes", {}).get("top", 0))]
        if len(tops) != 1:
            raise ValueError(f"netlist must have exactly one top module, found {tops!r}")
        top = tops[0]
    if top not in modules:
        raise ValueError(f"top module {top!r} not in netlist (modules: {sorted(modules)!r})")
    return modules[top]


def _net_names(module):
    """Bit number to ``(label, public)``; a public name wins over a hidden one."""
    names = {}
    for name, net in module.get("netnames", {}).items():
        public = not net.get("hide_name", 0)
        for idx, bit in enumerate(net["bits"]):
            if isinstance(bit, int) and (bit not in names or (public and names[bit][1] == 0)):
                clean = name[1:] if name.startswith("\\") else name
                label = clean if len(net["bits"]) == 1 else f"{clean}[{idx}]"
                names[bit] = (label, int(public))
    return names


class _Graph:
    """The timing graph of one module.

    ``arrival[bit] = (ns, lut levels on that path, max lut levels any path,
    cells any path, predecessor bit, cell type of the producing cell)``;
    ``sinks`` are ``(bit, setup, where, wire class)``; ``comb`` the cells with
    arcs, as ``(cell name, cell type, arcs by output bit, launch)``;
    ``driver`` maps an output bit to its index in ``comb``.
    """

    def __init__(self, model):
        self.model = model
        self.arrival = {}
        self.sinks = []
        self.comb = []
        self.driver = {}
        self.unmodelled = {}

    def add_ports(self, module):
        """Inputs of the unit launch at ``t_cko``, outputs capture with ``t_setup``."""
        for port in module.get("ports", {}).values():
            for bit in port["bits"]:
                if not isinstance(bit, int):
                    continue
                if port["direction"] == "input":
                    self.arrival[bit] = (self.model.t_cko, 0, 0, 0, None, "input")
                elif port["direction"] == "output":
                    self.sinks.append((bit, self.model.t_setup, "output port", None))

    def _add_endpoints(self, cname, ctype, cell, arcs, launch, capture, names):
        """A sequential (or unknown) cell: its outputs launch paths, its data inputs end them."""
        conns = cell.get("connections", {})
        ports = cell.get("port_directions", {})
        outs = [b for p, d in ports.items() if d == "output" for b in conns.get(p, [])
                if isinstance(b, int)]
        public = [names[b][0] for b in outs if b in names and names[b][1]]
        cell_label = f"{ctype} {public[0] if public else cname}"
        for p, d in ports.items():
            for bit in conns.get(p, []):
                if not isinstance(bit, int):
                    continue
                if d == "output" and p not in arcs:
                    self.arrival[bit] = (launch, 0, 0, 0, None, ctype)
                elif d == "input" and not _is_clock_pin(p):
                    wire = "ff" if p == "D" and ctype.startswith("FD") else None
                    self.sinks.append((bit, capture, f"{cell_label} .{p}", wire))

    @staticmethod
    def _out_arcs(ctype, conns, arcs):
        """Arcs by output bit: ``{out bit: [(in bit, delay, levels, wire), ...]}``."""
        out_arcs = {}
        for out_port, port_arcs in arcs.items():
            for oidx, obit in enumerate(conns.get(out_port, [])):
                if not isinstance(obit, int):
                    continue
                srcs = []
                for in_port, delay, levels, wire in port_arcs:
                    ibits = conns.get(in_port, [])
                    if ctype in ("CARRY4", "CARRY8") and in_port in ("S", "DI"):
                        ibits = ibits[:oidx + 1]
                    srcs += [(ibit, delay, levels, wire) for ibit in ibits if isinstance(ibit, int)]
                out_arcs[obit] = srcs
        return out_arcs

    def add_cells(self, module, names):
        """Every cell: endpoints of sequential ones, arcs of combinational ones."""
        for cname, cell in module.get("cells", {}).items():
            ctype = cell["type"]
            ports = cell.get("port_directions", {})
            kind, arcs, launch, capture = _timing_arcs(ctype, cell.get("parameters", {}), ports,
                                                       self.model)
            if kind == "pass":
                continue
            if kind == "unknown":
                self.unmodelled[ctype] = self.unmodelled.get(ctype, 0) + 1
            if kind in ("seq", "unknown"):
                self._add_endpoints(cname, ctype, cell, arcs, launch, capture, names)
            if not arcs:
                continue
            out_arcs = self._out_arcs(ctype, cell.get("connections", {}), arcs)
            self.driver.update({b: len(self.comb) for b in out_arcs})
            self.comb.append((cname, ctype, out_arcs, launch if kind == "seq" else None))

    def order(self):
        """Topological order of the combinational cells (Kahn); a loop is an error."""
        deps = [set() for _ in self.comb]
        users = [[] for _ in self.comb]
        for idx, (_, _, out_arcs, _) in enumerate(self.comb):
            for srcs in out_arcs.values():
                for ibit, *_ in srcs:
                    d = self.driver.get(ibit)
                    if d is not None and d != idx:
                        deps[idx].add(d)
            for d in deps[idx]:
                users[d].append(idx)
        pending = [len(d) for d in deps]
        order = [i for i, n in enumerate(pending) if n == 0]
        head = 0
        while head < len(order):
            i = order[head]
            head += 1
            for u in users[i]:
                pending[u] -= 1
                if pending[u] == 0:
                    order.append(u)
        if len(order) != len(self.comb):
            stuck = [self.comb[i][0] for i, n in enumerate(pending) if n][:5]
            raise ValueError(f"combinational loop in the netlist through cells {stuck!r}")
        return order

    def propagate(self):
        """Arrival times of every combinational output, in topological order."""
        for i in self.order():
            _, ctype, out_arcs, launch = self.comb[i]
            for obit, srcs in out_arcs.items():
                self.arrival[obit] = self._arrive(ctype, srcs, launch)

    def _arrive(self, ctype, srcs, launch):
        # a LUT-RAM or SRL output also launches its stored data
        base = (launch, 0, 0, 0, None, ctype) if launch is not None else None
        best = base
        max_lv = base[2] if base else 0
        max_cells = base[3] if base else 0
        for ibit, delay, levels, wire in srcs:
            a = self.arrival.get(ibit, _ZERO)
            t = a[0] + delay + (0.0 if _dedicated(a[5], wire) else self.model.t_net)
            if best is None or t > best[0]:
                best = (t, a[1] + levels, 0, 0, ibit, ctype)
            max_lv = max(max_lv, a[2] + levels)
            max_cells = max(max_cells, a[3] + 1)
        if best is None:
            best = (0.0, 0, 0, 0, None, ctype)
        return (best[0], best[1], max_lv, max_cells, best[4], best[5])

    def worst(self):
        """``((ns, end bit, where), most LUT levels, most cells)`` over every sink."""
        worst = None
        max_levels = 0
        max_cells = 0
        for bit, setup, where, wire in self.sinks:
            a = self.arrival.get(bit)
            if a is None:
                continue
            t = a[0] + (0.0 if _dedicated(a[5], wire) else self.model.t_net) + setup
            max_levels = max(max_levels, a[2])
            max_cells = max(max_cells, a[3])
            if worst is None or t > worst[0]:
                worst = (t, bit, where)
        if worst is None:
            m = self.model
            worst = (m.t_cko + m.t_net + m.t_setup, None, "-")
        return worst, max_levels, max_cells

    def trace_back(self, bit):
        """Cell types from the start of the path ending at ``bit`` to its end, and its start bit."""
        path = []
        start_bit = bit
        seen = set()
        while bit is not None and bit not in seen:
            seen.add(bit)
            a = self.arrival.get(bit)
            if a is None:
                break
            path.append(a[5])
            start_bit = bit
            bit = a[4]
        path.reverse()
        return path, start_bit


_ZERO = (0.0, 0, 0, 0, None, "const")


def logic_depth(netlist, family, top=None):
    """Longest paths and an Fmax estimate of a flattened, synthesised netlist.

    Parameters
    ----------
    netlist : dict
        Yosys ``write_json`` output after ``synth_xilinx -flatten``.
    family : str
        ``"xc2v"`` or ``"xc7"``: selects the :data:`DELAY_MODELS` entry.
    top : str, optional
        Top module name; by default the module with the ``top`` attribute.

    Returns
    -------
    LogicDepth

    Raises
    ------
    ValueError
        If ``family`` is unknown, the top module is missing, or the netlist has a
        combinational loop.
    """
    device_for_family(family)
    model = DELAY_MODELS[family]
    module = _top_module(netlist, top)
    names = _net_names(module)
    graph = _Graph(model)
    graph.add_ports(module)
    graph.add_cells(module, names)
    graph.propagate()
    worst, max_levels, max_cells = graph.worst()
    end_bit = worst[1]
    path, start_bit = graph.trace_back(end_bit)

    def label(b):
        return names.get(b, (f"<bit {b}>", 0))[0] if b is not None else "-"

    crit_levels = graph.arrival.get(end_bit, _ZERO)[1] if end_bit is not None else 0
    return LogicDepth(
        lut_levels=max_levels, critical_ns=worst[0], critical_lut_levels=crit_levels,
        critical_cells=path, critical_from=label(start_bit),
        critical_to=f"{label(end_bit)} ({worst[2]})",
        fmax_mhz=1000.0 / worst[0], model=model, cells_on_longest=max_cells,
        unmodelled=graph.unmodelled,
    )

