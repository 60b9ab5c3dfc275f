#!/usr/bin/env python3
"""A swarm agent in Python: the paper's self-propelled flocking controller (Virágh et al.
2014, Section 3, Eq. 2-7) as an external agent program of `swarm run --agent-cmd`.

It speaks the agent protocol of docs/AGENT_PROTOCOL.md (version 2) with the iceoryx2
Python bindings (iceoryx2 == 0.10.0) and the standard library only, or, on another machine
than the world's, the same protocol over zenoh (eclipse-zenoh == 1.10.2, §10: `--connect`),
and computes what our Rust agent computes bit for bit: the same neighbour table
(agent/src/neighbours.rs), the same equations in the same floating-point order
(agent/src/flocking.rs, pair.rs, sigmoid.rs, nalgebra's `norm()`), the same sensor clock
drawn from the same random stream (agent/src/clock.rs: Xoshiro256++ seeded like
common/model/src/rng.rs, rand 0.10's uniform f64, rand_distr 0.6's Ziggurat normal for
clock jitter), so that a lockstep run with Python agents writes the same trajectory.csv
and metrics.csv as one with ours.

Modes: lockstep and realtime (agent/src/process.rs) and free (agent/src/free.rs: own
timer on CLOCK_MONOTONIC, absolute deadlines, the fixes blackboard). The controller and
this life cycle are one; only the transport (`Ports` over iceoryx2, `ZenohPorts` over
zenoh) differs.

usage: flocking_agent.py --run-dir DIR --run-id ID --id N --world-pid PID
       (the four arguments `swarm run --agent-cmd` appends; the environment's SWARM_RUN_DIR,
       SWARM_RUN_ID, SWARM_AGENT_ID and SWARM_WORLD_PID fill in what is not given)
       flocking_agent.py --connect tcp/HOST:PORT --run RUN --id K --token-file FILE
       (a remote agent of `swarm run --remote`: the arguments of the `swarm agent
       --connect ...` line the supervisor prints; the welcome brings the configuration)
       flocking_agent.py --self-test ...   (checks without a world, see `self_test`)

Exit codes: 0 on the shutdown flag or SIGINT/SIGTERM, 1 on a failure (a service that
cannot be opened, the world gone; over zenoh: no world answered within 30 s), 2 on bad
arguments or a configuration it cannot run (another controller than the paper's flocking
one; over zenoh: a hello the world refused, an unreadable token file), and over zenoh 3
when the world is gone (as `swarm agent --connect`).

Not for: the target-tracking or boids controllers, the hostile agent of the tests
(`--hostile`), or anything the world decides (range, delay, physics).
"""

import ctypes
import json
import math
import os
import re
import signal
import struct
import sys
import threading
import time
import tomllib
from collections import deque

PROTOCOL_VERSION = 2
HELLO_SEQ = 0
SENSE_FLAG_SHUTDOWN = 1
SENSE_FLAG_REJOIN = 2

# Limits of common/ipc/src/limits.rs (docs/AGENT_PROTOCOL.md §3).
SENSE_PUBLISHERS = 1
SENSE_SUBSCRIBERS = 2
SENSE_BUFFER = 2
FREE_SENSE_BUFFER_MAX = 256
COMMAND_PUBLISHERS = 1
COMMAND_SUBSCRIBERS = 1
COMMAND_BUFFER = 16
PER_AGENT_NODES = 4
WAKE_NOTIFIERS = 1
WAKE_LISTENERS = 2

# How long a wait on the wake event lasts before the agent looks again (s), and how
# often a free-running agent checks that the world is alive (ns): as our agent.
WAKE_WAIT_S = 0.5
WORLD_CHECK_NS = 500_000_000

U64 = (1 << 64) - 1


class Usage(Exception):
    """Bad arguments or a configuration this program refuses: exit code 2."""


class Failure(Exception):
    """A failure while running (a service, the world): exit code 1."""

    code = 1


class Refused(Failure):
    """Over zenoh: the world refused this agent's hello, or its token file is unusable
    (bad input, exit code 2, as `swarm agent --connect`)."""

    code = 2


class WorldGone(Failure):
    """Over zenoh: the world went away without saying the run is over (exit code 3, as
    `swarm agent --connect` and a local agent of ours)."""

    code = 3


# ---------------------------------------------------------------------------------------
# Wire types (docs/AGENT_PROTOCOL.md §4): ctypes structures with the iceoryx2 type names.
# ---------------------------------------------------------------------------------------

Vec3Array = ctypes.c_double * 3


class RadioMsg(ctypes.Structure):
    _fields_ = [
        ("sender", ctypes.c_uint32),
        ("_reserved", ctypes.c_uint32),
        ("sent_at", ctypes.c_double),
        ("arrived_at", ctypes.c_double),
        ("pos", Vec3Array),
        ("vel", Vec3Array),
    ]

    @staticmethod
    def type_name():
        return "swarm::RadioMsg::v1"


class SenseHeader(ctypes.Structure):
    _fields_ = [
        ("version", ctypes.c_uint32),
        ("agent", ctypes.c_uint32),
        ("seq", ctypes.c_uint64),
        ("step", ctypes.c_uint64),
        ("t", ctypes.c_double),
        ("pos", Vec3Array),
        ("vel", Vec3Array),
        ("target", Vec3Array),
        ("n_msgs", ctypes.c_uint32),
        ("flags", ctypes.c_uint32),
    ]

    @staticmethod
    def type_name():
        return "swarm::SenseHeader::v1"


class Broadcast(ctypes.Structure):
    _fields_ = [
        ("pos", Vec3Array),
        ("vel", Vec3Array),
        ("stamp", ctypes.c_double),
        ("enabled", ctypes.c_uint32),
        ("_reserved", ctypes.c_uint32),
    ]

    @staticmethod
    def type_name():
        return "swarm::Broadcast::v1"


class Command(ctypes.Structure):
    _fields_ = [
        ("version", ctypes.c_uint32),
        ("agent", ctypes.c_uint32),
        ("seq", ctypes.c_uint64),
        ("desired_vel", Vec3Array),
        ("next_tick", ctypes.c_double),
        ("broadcast", Broadcast),
        ("tick_at", ctypes.c_double),
        ("wake_late_ns", ctypes.c_uint64),
        ("compute_ns", ctypes.c_uint64),
        ("skipped_ticks", ctypes.c_uint32),
        ("_reserved", ctypes.c_uint32),
    ]

    @staticmethod
    def type_name():
        return "swarm::Command::v2"


class Fix(ctypes.Structure):
    _fields_ = [
        ("version", ctypes.c_uint32),
        ("agent", ctypes.c_uint32),
        ("step", ctypes.c_uint64),
        ("t", ctypes.c_double),
        ("pos", Vec3Array),
        ("vel", Vec3Array),
        ("target", Vec3Array),
        ("epoch_t", ctypes.c_double),
        ("epoch_ns", ctypes.c_uint64),
        ("rejoin", ctypes.c_uint32),
        ("flags", ctypes.c_uint32),
    ]

    @staticmethod
    def type_name():
        return "swarm::Fix::v2"


# Sizes of §4; checked at start-up (a mismatch would fail the open with IncompatibleTypes).
WIRE_SIZES = {RadioMsg: 72, SenseHeader: 112, Broadcast: 64, Command: 144, Fix: 120}

# The raw layouts, for copying a sample out of shared memory in one call.
SENSE_HEADER_FMT = struct.Struct("<IIQQd3d3d3dII")
RADIO_MSG_FMT = struct.Struct("<I4xdd3d3d")


def check_wire_sizes():
    for t, size in WIRE_SIZES.items():
        if ctypes.sizeof(t) != size or ctypes.alignment(t) != 8:
            raise Failure(
                f"{t.type_name()} is {ctypes.sizeof(t)} bytes aligned to "
                f"{ctypes.alignment(t)}; the protocol says {size} bytes aligned to 8"
            )
    assert SENSE_HEADER_FMT.size == 112 and RADIO_MSG_FMT.size == 72


# ---------------------------------------------------------------------------------------
# Random streams: common/model/src/rng.rs (Xoshiro256PlusPlus from rand_xoshiro 0.8,
# seed_from_u64 through SplitMix64) and the draws of rand 0.10 / rand_distr 0.6.
# ---------------------------------------------------------------------------------------

STREAM_CLOCK = 5  # swarm_model::rng::Stream::Clock


def mix(z):
    """The SplitMix64 finaliser of rng.rs: a bijective mix of 64 bits."""
    z = (z + 0x9E3779B97F4A7C15) & U64
    z = ((z ^ (z >> 30)) * 0xBF58476D1CE4E5B9) & U64
    z = ((z ^ (z >> 27)) * 0x94D049BB133111EB) & U64
    return z ^ (z >> 31)


def rotl(x, k):
    return ((x << k) | (x >> (64 - k))) & U64


def f64_from_bits(b):
    return struct.unpack("<d", struct.pack("<Q", b))[0]


def bits_of(x):
    return struct.unpack("<Q", struct.pack("<d", x))[0]


class Xoshiro256PlusPlus:
    """rand_xoshiro's Xoshiro256PlusPlus, seeded as `SeedableRng::seed_from_u64` does:
    four SplitMix64 outputs, little-endian, are the state (an all-zero seed, which
    SplitMix64 never gives from four outputs in practice, maps to SplitMix64(0)'s)."""

    def __init__(self, seed):
        x = seed & U64
        s = []
        for _ in range(4):
            x = (x + 0x9E3779B97F4A7C15) & U64
            z = x
            z = ((z ^ (z >> 30)) * 0xBF58476D1CE4E5B9) & U64
            z = ((z ^ (z >> 27)) * 0x94D049BB133111EB) & U64
            s.append(z ^ (z >> 31))
        if not any(s):
            s = Xoshiro256PlusPlus(0).s
        self.s = s

    def next_u64(self):
        s0, s1, s2, s3 = self.s
        result = (rotl((s0 + s3) & U64, 23) + s0) & U64
        t = (s1 << 17) & U64
        s2 ^= s0
        s3 ^= s1
        s1 ^= s2
        s0 ^= s3
        s2 ^= t
        s3 = rotl(s3, 45)
        self.s = [s0, s1, s2, s3]
        return result

    def random_f64(self):
        """rand 0.10's `random::<f64>()` (StandardUniform): 53 bits, [0, 1)."""
        return float(self.next_u64() >> 11) * (1.0 / float(1 << 53))

    def open01(self):
        """rand 0.10's `Open01` for f64: 52 bits, (0, 1)."""
        fraction = self.next_u64() >> 12
        return f64_from_bits(fraction | (1023 << 52)) - (1.0 - 2.0**-52 / 2.0)


def stream(seed, which, agent_id):
    """swarm_model::rng::stream: the generator of `which` for agent `agent_id`."""
    return Xoshiro256PlusPlus(mix(mix(mix(seed) ^ which) ^ agent_id))


# The Ziggurat tables of rand_distr 0.6 (src/ziggurat_tables.rs), transcribed.
ZIG_NORM_R = 3.654152885361008796
ZIG_NORM_X = (
    3.910757959537090045, 3.654152885361008796, 3.449278298560964462, 3.320244733839166074,
    3.224575052047029100, 3.147889289517149969, 3.083526132001233044, 3.027837791768635434,
    2.978603279880844834, 2.934366867207854224, 2.894121053612348060, 2.857138730872132548,
    2.822877396825325125, 2.790921174000785765, 2.760944005278822555, 2.732685359042827056,
    2.705933656121858100, 2.680514643284522158, 2.656283037575502437, 2.633116393630324570,
    2.610910518487548515, 2.589575986706995181, 2.569035452680536569, 2.549221550323460761,
    2.530075232158516929, 2.511544441625342294, 2.493583041269680667, 2.476149939669143318,
    2.459208374333311298, 2.442725318198956774, 2.426670984935725972, 2.411018413899685520,
    2.395743119780480601, 2.380822795170626005, 2.366237056715818632, 2.351967227377659952,
    2.337996148795031370, 2.324308018869623016, 2.310888250599850036, 2.297723348901329565,
    2.284800802722946056, 2.272108990226823888, 2.259637095172217780, 2.247375032945807760,
    2.235313384928327984, 2.223443340090905718, 2.211756642882544366, 2.200245546609647995,
    2.188902771624720689, 2.177721467738641614, 2.166695180352645966, 2.155817819875063268,
    2.145083634046203613, 2.134487182844320152, 2.124023315687815661, 2.113687150684933957,
    2.103474055713146829, 2.093379631137050279, 2.083399693996551783, 2.073530263516978778,
    2.063767547809956415, 2.054107931648864849, 2.044547965215732788, 2.035084353727808715,
    2.025713947862032960, 2.016433734904371722, 2.007240830558684852, 1.998132471356564244,
    1.989106007615571325, 1.980158896898598364, 1.971288697931769640, 1.962493064942461896,
    1.953769742382734043, 1.945116560006753925, 1.936531428273758904, 1.928012334050718257,
    1.919557336591228847, 1.911164563769282232, 1.902832208548446369, 1.894558525668710081,
    1.886341828534776388, 1.878180486290977669, 1.870072921069236838, 1.862017605397632281,
    1.854013059758148119, 1.846057850283119750, 1.838150586580728607, 1.830289919680666566,
    1.822474540091783224, 1.814703175964167636, 1.806974591348693426, 1.799287584547580199,
    1.791640986550010028, 1.784033659547276329, 1.776464495522344977, 1.768932414909077933,
    1.761436365316706665, 1.753975320315455111, 1.746548278279492994, 1.739154261283669012,
    1.731792314050707216, 1.724461502945775715, 1.717160915015540690, 1.709889657069006086,
    1.702646854797613907, 1.695431651932238548, 1.688243209434858727, 1.681080704722823338,
    1.673943330923760353, 1.666830296159286684, 1.659740822855789499, 1.652674147080648526,
    1.645629517902360339, 1.638606196773111146, 1.631603456932422036, 1.624620582830568427,
    1.617656869570534228, 1.610711622367333673, 1.603784156023583041, 1.596873794420261339,
    1.589979870021648534, 1.583101723393471438, 1.576238702733332886, 1.569390163412534456,
    1.562555467528439657, 1.555733983466554893, 1.548925085471535512, 1.542128153226347553,
    1.535342571438843118, 1.528567729435024614, 1.521803020758293101, 1.515047842773992404,
    1.508301596278571965, 1.501563685112706548, 1.494833515777718391, 1.488110497054654369,
    1.481394039625375747, 1.474683555695025516, 1.467978458615230908, 1.461278162507407830,
    1.454582081885523293, 1.447889631277669675, 1.441200224845798017, 1.434513276002946425,
    1.427828197027290358, 1.421144398672323117, 1.414461289772464658, 1.407778276843371534,
    1.401094763676202559, 1.394410150925071257, 1.387723835686884621, 1.381035211072741964,
    1.374343665770030531, 1.367648583594317957, 1.360949343030101844, 1.354245316759430606,
    1.347535871177359290, 1.340820365893152122, 1.334098153216083604, 1.327368577624624679,
    1.320630975217730096, 1.313884673146868964, 1.307128989027353860, 1.300363230327433728,
    1.293586693733517645, 1.286798664489786415, 1.279998415710333237, 1.273185207661843732,
    1.266358287014688333, 1.259516886060144225, 1.252660221891297887, 1.245787495544997903,
    1.238897891102027415, 1.231990574742445110, 1.225064693752808020, 1.218119375481726552,
    1.211153726239911244, 1.204166830140560140, 1.197157747875585931, 1.190125515422801650,
    1.183069142678760732, 1.175987612011489825, 1.168879876726833800, 1.161744859441574240,
    1.154581450355851802, 1.147388505416733873, 1.140164844363995789, 1.132909248648336975,
    1.125620459211294389, 1.118297174115062909, 1.110938046009249502, 1.103541679420268151,
    1.096106627847603487, 1.088631390649514197, 1.081114409698889389, 1.073554065787871714,
    1.065948674757506653, 1.058296483326006454, 1.050595664586207123, 1.042844313139370538,
    1.035040439828605274, 1.027181966030751292, 1.019266717460529215, 1.011292417434978441,
    1.003256679539591412, 0.995156999629943084, 0.986990747093846266, 0.978755155288937750,
    0.970447311058864615, 0.962064143217605250, 0.953602409875572654, 0.945058684462571130,
    0.936429340280896860, 0.927710533396234771, 0.918898183643734989, 0.909987953490768997,
    0.900975224455174528, 0.891855070726792376, 0.882622229578910122, 0.873271068082494550,
    0.863795545546826915, 0.854189171001560554, 0.844444954902423661, 0.834555354079518752,
    0.824512208745288633, 0.814306670128064347, 0.803929116982664893, 0.793369058833152785,
    0.782615023299588763, 0.771654424216739354, 0.760473406422083165, 0.749056662009581653,
    0.737387211425838629, 0.725446140901303549, 0.713212285182022732, 0.700661841097584448,
    0.687767892786257717, 0.674499822827436479, 0.660822574234205984, 0.646695714884388928,
    0.632072236375024632, 0.616896989996235545, 0.601104617743940417, 0.584616766093722262,
    0.567338257040473026, 0.549151702313026790, 0.529909720646495108, 0.509423329585933393,
    0.487443966121754335, 0.463634336771763245, 0.437518402186662658, 0.408389134588000746,
    0.375121332850465727, 0.335737519180459465, 0.286174591747260509, 0.215241895913273806,
    0.000000000000000000,
)
ZIG_NORM_F = (
    0.000477467764586655, 0.001260285930498598, 0.002609072746106363, 0.004037972593371872,
    0.005522403299264754, 0.007050875471392110, 0.008616582769422917, 0.010214971439731100,
    0.011842757857943104, 0.013497450601780807, 0.015177088307982072, 0.016880083152595839,
    0.018605121275783350, 0.020351096230109354, 0.022117062707379922, 0.023902203305873237,
    0.025705804008632656, 0.027527235669693315, 0.029365939758230111, 0.031221417192023690,
    0.033093219458688698, 0.034980941461833073, 0.036884215688691151, 0.038802707404656918,
    0.040736110656078753, 0.042684144916619378, 0.044646552251446536, 0.046623094902089664,
    0.048613553216035145, 0.050617723861121788, 0.052635418276973649, 0.054666461325077916,
    0.056710690106399467, 0.058767952921137984, 0.060838108349751806, 0.062921024437977854,
    0.065016577971470438, 0.067124653828023989, 0.069245144397250269, 0.071377949059141965,
    0.073522973714240991, 0.075680130359194964, 0.077849336702372207, 0.080030515814947509,
    0.082223595813495684, 0.084428509570654661, 0.086645194450867782, 0.088873592068594229,
    0.091113648066700734, 0.093365311913026619, 0.095628536713353335, 0.097903279039215627,
    0.100189498769172020, 0.102487158942306270, 0.104796225622867056, 0.107116667775072880,
    0.109448457147210021, 0.111791568164245583, 0.114145977828255210, 0.116511665626037014,
    0.118888613443345698, 0.121276805485235437, 0.123676228202051403, 0.126086870220650349,
    0.128508722280473636, 0.130941777174128166, 0.133386029692162844, 0.135841476571757352,
    0.138308116449064322, 0.140785949814968309, 0.143274978974047118, 0.145775208006537926,
    0.148286642733128721, 0.150809290682410169, 0.153343161060837674, 0.155888264725064563,
    0.158444614156520225, 0.161012223438117663, 0.163591108232982951, 0.166181285765110071,
    0.168782774801850333, 0.171395595638155623, 0.174019770082499359, 0.176655321444406654,
    0.179302274523530397, 0.181960655600216487, 0.184630492427504539, 0.187311814224516926,
    0.190004651671193070, 0.192709036904328807, 0.195425003514885592, 0.198152586546538112,
    0.200891822495431333, 0.203642749311121501, 0.206405406398679298, 0.209179834621935651,
    0.211966076307852941, 0.214764175252008499, 0.217574176725178370, 0.220396127481011589,
    0.223230075764789593, 0.226076071323264877, 0.228934165415577484, 0.231804410825248525,
    0.234686861873252689, 0.237581574432173676, 0.240488605941449107, 0.243408015423711988,
    0.246339863502238771, 0.249284212419516704, 0.252241126056943765, 0.255210669955677150,
    0.258192911338648023, 0.261187919133763713, 0.264195763998317568, 0.267216518344631837,
    0.270250256366959984, 0.273297054069675804, 0.276356989296781264, 0.279430141762765316,
    0.282516593084849388, 0.285616426816658109, 0.288729728483353931, 0.291856585618280984,
    0.294997087801162572, 0.298151326697901342, 0.301319396102034120, 0.304501391977896274,
    0.307697412505553769, 0.310907558127563710, 0.314131931597630143, 0.317370638031222396,
    0.320623784958230129, 0.323891482377732021, 0.327173842814958593, 0.330470981380537099,
    0.333783015832108509, 0.337110066638412809, 0.340452257045945450, 0.343809713148291340,
    0.347182563958251478, 0.350570941482881204, 0.353974980801569250, 0.357394820147290515,
    0.360830600991175754, 0.364282468130549597, 0.367750569780596226, 0.371235057669821344,
    0.374736087139491414, 0.378253817247238111, 0.381788410875031348, 0.385340034841733958,
    0.388908860020464597, 0.392495061461010764, 0.396098818517547080, 0.399720314981931668,
    0.403359739222868885, 0.407017284331247953, 0.410693148271983222, 0.414387534042706784,
    0.418100649839684591, 0.421832709231353298, 0.425583931339900579, 0.429354541031341519,
    0.433144769114574058, 0.436954852549929273, 0.440785034667769915, 0.444635565397727750,
    0.448506701509214067, 0.452398706863882505, 0.456311852680773566, 0.460246417814923481,
    0.464202689050278838, 0.468180961407822172, 0.472181538469883255, 0.476204732721683788,
    0.480250865911249714, 0.484320269428911598, 0.488413284707712059, 0.492530263646148658,
    0.496671569054796314, 0.500837575128482149, 0.505028667945828791, 0.509245245998136142,
    0.513487720749743026, 0.517756517232200619, 0.522052074674794864, 0.526374847174186700,
    0.530725304406193921, 0.535103932383019565, 0.539511234259544614, 0.543947731192649941,
    0.548413963257921133, 0.552910490428519918, 0.557437893621486324, 0.561996775817277916,
    0.566587763258951771, 0.571211506738074970, 0.575868682975210544, 0.580559996103683473,
    0.585286179266300333, 0.590047996335791969, 0.594846243770991268, 0.599681752622167719,
    0.604555390700549533, 0.609468064928895381, 0.614420723892076803, 0.619414360609039205,
    0.624450015550274240, 0.629528779928128279, 0.634651799290960050, 0.639820277456438991,
    0.645035480824251883, 0.650298743114294586, 0.655611470583224665, 0.660975147780241357,
    0.666391343912380640, 0.671861719900766374, 0.677388036222513090, 0.682972161648791376,
    0.688616083008527058, 0.694321916130032579, 0.700091918140490099, 0.705928501336797409,
    0.711834248882358467, 0.717811932634901395, 0.723864533472881599, 0.729995264565802437,
    0.736207598131266683, 0.742505296344636245, 0.748892447223726720, 0.755373506511754500,
    0.761953346841546475, 0.768637315803334831, 0.775431304986138326, 0.782341832659861902,
    0.789376143571198563, 0.796542330428254619, 0.803849483176389490, 0.811307874318219935,
    0.818929191609414797, 0.826726833952094231, 0.834716292992930375, 0.842915653118441077,
    0.851346258465123684, 0.860033621203008636, 0.869008688043793165, 0.878309655816146839,
    0.887984660763399880, 0.898095921906304051, 0.908726440060562912, 0.919991505048360247,
    0.932060075968990209, 0.945198953453078028, 0.959879091812415930, 0.977101701282731328,
    1.000000000000000000,
)


def standard_normal(rng):
    """rand_distr 0.6's `StandardNormal` for f64: the Ziggurat method (utils.rs
    `ziggurat`, symmetric, with normal.rs's pdf and tail), on the tables above."""
    while True:
        bits = rng.next_u64()
        i = bits & 0xFF
        # (bits >> 12) as a double in [2, 4), minus 3: u in [-1, 1).
        u = f64_from_bits((bits >> 12) | ((1023 + 1) << 52)) - 3.0
        x = u * ZIG_NORM_X[i]
        if abs(x) < ZIG_NORM_X[i + 1]:
            return x
        if i == 0:
            return normal_tail(rng, u)
        if ZIG_NORM_F[i + 1] + (ZIG_NORM_F[i] - ZIG_NORM_F[i + 1]) * rng.random_f64() < math.exp(
            -x * x / 2.0
        ):
            return x


def normal_tail(rng, u):
    """The Ziggurat's base strip (normal.rs `zero_case`): a draw from the tail beyond R."""
    x = 1.0
    y = 0.0
    while -2.0 * y < x * x:
        x_ = rng.open01()
        y_ = rng.open01()
        x = math.log(x_) / ZIG_NORM_R
        y = math.log(y_)
    if u < 0.0:
        return x - ZIG_NORM_R
    return ZIG_NORM_R - x


# ---------------------------------------------------------------------------------------
# Vectors: 3-tuples of floats, with nalgebra's operation order (Vector3::norm is
# sqrt(0 + ((x x + y y) + z z)); scalar products and quotients are per component).
# ---------------------------------------------------------------------------------------

ZERO = (0.0, 0.0, 0.0)


def norm(v):
    return math.sqrt(0.0 + (v[0] * v[0] + v[1] * v[1] + v[2] * v[2]))


def unit_or_zero(v):
    """vecmath.rs: v / |v|, or the zero vector when |v| is 0 or not finite."""
    n = norm(v)
    if n > 0.0 and math.isfinite(n):
        return (v[0] / n, v[1] / n, v[2] / n)
    return ZERO


def saturate(v, v_max):
    """vecmath.rs: v with its magnitude capped at v_max, direction kept."""
    n = norm(v)
    if n > v_max and n > 0.0:
        k = v_max / n
        return (v[0] * k, v[1] * k, v[2] * k)
    return v


def f64_min(a, b):
    """Rust's f64::min: the smaller, or the one that is not NaN."""
    if a != a:
        return b
    if b != b:
        return a
    return a if a < b else b


def f64_max(a, b):
    """Rust's f64::max: the larger, or the one that is not NaN."""
    if a != a:
        return b
    if b != b:
        return a
    return a if a > b else b


# ---------------------------------------------------------------------------------------
# The equations of Section 3 (agent/src/flocking.rs, pair.rs, sigmoid.rs).
# ---------------------------------------------------------------------------------------


def self_propulsion_eq2(v_i, v_flock):
    """Eq. (2): v_i^SPP = v_flock v_i / |v_i|; zero for an agent at rest."""
    u = unit_or_zero(v_i)
    return (u[0] * v_flock, u[1] * v_flock, u[2] * v_flock)


def repulsion_eq3(d_ij, repulsion, r0):
    """Eq. (3): v_ij^rep = D (|d_ij| - r_0) / |d_ij| d_ij for |d_ij| <= r_0, d_ij = x_j - x_i;
    zero beyond r_0 and at |d_ij| = 0."""
    dist = norm(d_ij)
    if dist > r0 or dist == 0.0:
        return ZERO
    k = repulsion * (dist - r0) / dist
    return (d_ij[0] * k, d_ij[1] * k, d_ij[2] * k)


def viscous_friction_eq4(d_ij, v_i, v_j, friction, r_min):
    """Eq. (4): v_ij^frict = C_frict (v_j - v_i) / max(r_min, |d_ij|)^2."""
    r = f64_max(norm(d_ij), r_min)
    k = friction / (r * r)
    return ((v_j[0] - v_i[0]) * k, (v_j[1] - v_i[1]) * k, (v_j[2] - v_i[2]) * k)


def arena_edge_distance_eq5(x_rel, arena_size, dims):
    """R~ of Eq. (5): the distance from the arena centre to the edge of the square (cube)
    of side R along the ray towards x_rel, (R/2) |x| / max_k |x_k|; R/2 at the centre."""
    half = arena_size / 2.0
    r = norm(x_rel)
    largest = 0.0
    for c in x_rel[:dims]:
        largest = f64_max(largest, abs(c))
    if largest == 0.0:
        return half
    return half * r / largest


def sigmoid_eq6(x, r, d):
    """Eq. (6), corrected as in sigmoid.rs: 0 on [0, R], 1 above R + d,
    0.5 (sin(pi/d (x - R) - pi/2) + 1) in between."""
    if x <= r:
        return 0.0
    if x >= r + d:
        return 1.0
    return 0.5 * (math.sin(math.pi / d * (x - r) - math.pi / 2.0) + 1.0)


def shill_wall_eq5(x_i, v_i, p):
    """Eq. (5): v_i^shill = C_shill s(|x_a - x_i|, R~, d) (v_flock (x_a - x_i)/|x_a - x_i| - v_i)
    with the arena centre x_a at the origin."""
    to_centre = (-x_i[0], -x_i[1], -x_i[2])
    r = norm(to_centre)
    edge = arena_edge_distance_eq5(x_i, p.arena_size, p.dims)
    s = sigmoid_eq6(r, edge, p.wall_width)
    if s == 0.0:
        return ZERO
    u = unit_or_zero(to_centre)
    k = p.shill * s
    return (
        (u[0] * p.v_flock - v_i[0]) * k,
        (u[1] * p.v_flock - v_i[1]) * k,
        (u[2] * p.v_flock - v_i[2]) * k,
    )


def pair_terms_eq3_eq4(x_i, v_i, neighbours, p):
    """The sum over neighbours (in ascending id) of Eq. (3) + Eq. (4)."""
    sx = sy = sz = 0.0
    for n in neighbours:
        x_j, v_j = n[1], n[2]
        d_ij = (x_j[0] - x_i[0], x_j[1] - x_i[1], x_j[2] - x_i[2])
        rep = repulsion_eq3(d_ij, p.repulsion, p.r0)
        fr = viscous_friction_eq4(d_ij, v_i, v_j, p.friction, p.r_min)
        sx += rep[0] + fr[0]
        sy += rep[1] + fr[1]
        sz += rep[2] + fr[2]
    return (sx, sy, sz)


def flocking_velocity_eq7(x_i, v_i, neighbours, p):
    """Eq. (7): v_i^d = v_i^SPP + v_i^shill + sum_j (v_ij^rep + v_ij^frict), not yet
    saturated at v_max."""
    a = self_propulsion_eq2(v_i, p.v_flock)
    b = shill_wall_eq5(x_i, v_i, p)
    c = pair_terms_eq3_eq4(x_i, v_i, neighbours, p)
    return (a[0] + b[0] + c[0], a[1] + b[1] + c[1], a[2] + b[2] + c[2])


# ---------------------------------------------------------------------------------------
# The neighbour table (agent/src/neighbours.rs): latest message per sender, by id.
# An entry is (id, pos, vel, sent_at, arrived_at).
# ---------------------------------------------------------------------------------------


class NeighbourTable:
    def __init__(self):
        self.entries = []
        self.rejected = 0

    def merge(self, own_id, msgs):
        """Merges delivered messages (tuples as RADIO_MSG_FMT unpacks them): a message
        replaces the held one only if it was sent later; non-finite ones and own ones
        are dropped."""
        incoming = []
        for m in msgs:
            sender, sent_at, arrived_at = m[0], m[1], m[2]
            if sender == own_id or not all(math.isfinite(x) for x in m[1:]):
                self.rejected += 1
                continue
            incoming.append((sender, (m[3], m[4], m[5]), (m[6], m[7], m[8]), sent_at, arrived_at))
        if not incoming:
            return
        # Stable sort by (sender, sent_at) with f64::total_cmp's order on finite values
        # (-0.0 before +0.0), as neighbours.rs sorts.
        incoming.sort(key=lambda n: (n[0], n[3], math.copysign(1.0, n[3])))
        old, new = self.entries, incoming
        merged = []
        i = j = 0
        while i < len(old) or j < len(new):
            if j == len(new) or (i < len(old) and old[i][0] < new[j][0]):
                merged.append(old[i])
                i += 1
                continue
            nid = new[j][0]
            best = new[j]
            j += 1
            while j < len(new) and new[j][0] == nid:
                if new[j][3] > best[3]:
                    best = new[j]
                j += 1
            if i < len(old) and old[i][0] == nid:
                if best[3] <= old[i][3]:
                    best = old[i]
                i += 1
            merged.append(best)
        self.entries = merged

    def expire(self, now, timeout):
        """Forgets neighbours whose last message arrived more than `timeout` before now."""
        limit = timeout + 1e-9
        self.entries = [e for e in self.entries if now - e[4] <= limit]


# ---------------------------------------------------------------------------------------
# The sensor clock (agent/src/clock.rs).
# ---------------------------------------------------------------------------------------


def f64_to_u64(x):
    """Rust's `as u64` of a double: truncated, saturating, NaN to 0."""
    if x != x or x <= 0.0:
        return 0
    if x >= 18446744073709551615.0:
        return U64
    return int(x)


class SensorClock:
    """Period t_s (1 + drift), a phase, Gaussian jitter, from the agent's clock stream."""

    def __init__(self, cfg, agent_id):
        self.rng = stream(cfg.seed, STREAM_CLOCK, agent_id)
        t_s = cfg.sensor_period
        u = self.rng.random_f64()
        self.phase = 0.0 if cfg.phase == "sync" else u * t_s
        w = self.rng.random_f64()
        drift = (2.0 * w - 1.0) * cfg.drift_ppm * 1e-6
        self.period = t_s * (1.0 + drift)
        self.jitter = cfg.jitter
        self.dt = cfg.dt
        self.k = 0
        self.at = self.phase

    def nominal(self, k):
        return self.phase + float(k) * self.period

    def tick_time(self, k):
        nominal = self.nominal(k)
        if self.jitter > 0.0:
            z = standard_normal(self.rng)
            return f64_max(nominal + self.jitter * z, 0.0)
        return nominal

    def first_tick(self):
        self.k = 0
        self.at = self.tick_time(0)
        return self.at

    def next_tick(self, now):
        """The next tick after `now` (the instant being served); ticks a late answer
        passed are skipped, a drawn instant at or before `now` is clamped to now + dt."""
        if now > self.at:
            reached = now - (self.at - self.nominal(self.k))
        else:
            reached = self.nominal(self.k)
        self.k += 1
        if self.nominal(self.k) <= reached:
            behind = f64_to_u64(f64_max(math.floor((reached - self.phase) / self.period), 0.0))
            self.k = max(self.k, behind)
            while self.nominal(self.k) <= reached:
                self.k += 1
        t = self.tick_time(self.k)
        self.at = now + self.dt if t <= now else t
        return self.at


# ---------------------------------------------------------------------------------------
# The agent (agent/src/agent.rs with the flocking controller).
# ---------------------------------------------------------------------------------------


class Agent:
    def __init__(self, agent_id, cfg):
        self.id = agent_id
        self.cfg = cfg
        self.table = NeighbourTable()
        self.clock = SensorClock(cfg, agent_id)
        self.ticks = 0

    def hello(self):
        """seq = HELLO_SEQ, the first tick, no broadcast."""
        c = Command()
        c.version = PROTOCOL_VERSION
        c.agent = self.id
        c.seq = HELLO_SEQ
        c.next_tick = self.clock.first_tick()
        return c

    def on_sense(self, h, msgs):
        """Answers one sense sample `h` (a tuple as SENSE_HEADER_FMT unpacks it) with its
        radio messages; returns the Command, or a string saying why it was refused."""
        version, agent, seq, t = h[0], h[1], h[2], h[4]
        pos, vel = h[5:8], h[8:11]  # h[11:14], the target: not used by Eq. (7)
        if version != PROTOCOL_VERSION:
            return f"sense sample has protocol version {version}, this agent speaks {PROTOCOL_VERSION}"
        if agent != self.id:
            return f"sense sample for agent {agent} reached agent {self.id}"
        if not (math.isfinite(t) and all(math.isfinite(x) for x in h[5:14])):
            return "sense sample holds a non-finite time, position or velocity"
        self.table.merge(self.id, msgs)
        self.table.expire(t, self.cfg.neighbour_timeout)
        v_d = saturate(
            flocking_velocity_eq7(pos, vel, self.table.entries, self.cfg), self.cfg.v_max
        )
        self.ticks += 1
        c = Command()
        c.version = PROTOCOL_VERSION
        c.agent = self.id
        c.seq = seq
        c.desired_vel = v_d
        c.next_tick = self.clock.next_tick(t)
        c.broadcast.pos = pos
        c.broadcast.vel = vel
        c.broadcast.stamp = t
        c.broadcast.enabled = 1
        c.tick_at = t
        return c


# ---------------------------------------------------------------------------------------
# The run's configuration (the resolved config.toml of the run directory; the defaults of
# common/model/src/config.rs for a key it lacks).
# ---------------------------------------------------------------------------------------

DEFAULTS = {
    "scenario": "flocking",
    "agents": 10,
    "seed": 1,
    "robot": {"v_max": 4.0, "sensor_period": 0.2},
    "radio": {"neighbour_timeout": 1.0},
    "flocking": {
        "v_flock": 2.0,
        "repulsion": 1.0,
        "r0": 8.0,
        "friction": 20.0,
        "r_min": 1.0,
        "arena_size": 100.0,
        "shill": 2.0,
        "wall_width": 2.0,
    },
    "agent": {"controller": "paper"},
    "clock": {
        "mode": "lockstep",
        "dt": 0.01,
        "speed": 1.0,
        "phase": "random",
        "drift_ppm": 0.0,
        "jitter": 0.0,
        "agent_timeout": 1.0,
    },
    "space": {"dims": 2},
}


class RunConfig:
    """What this agent needs of a run's configuration, checked."""

    def __init__(self, table, path):
        def get(section, key):
            src = table if section is None else table.get(section, {})
            dflt = DEFAULTS[key] if section is None else DEFAULTS[section][key]
            if not isinstance(src, dict):
                raise Usage(f"{path}: [{section}] is not a table")
            return src.get(key, dflt), (key if section is None else f"{section}.{key}")

        def number(section, key, positive=False, nonneg=False):
            v, name = get(section, key)
            if isinstance(v, bool) or not isinstance(v, (int, float)):
                raise Usage(f"{path}: {name} = {v!r} is not a number")
            v = float(v)
            if not math.isfinite(v) or (positive and v <= 0.0) or (nonneg and v < 0.0):
                need = "> 0" if positive else ">= 0" if nonneg else "finite"
                raise Usage(f"{path}: {name} = {v!r}; it must be {need}")
            return v

        def integer(section, key, lo, hi):
            v, name = get(section, key)
            if isinstance(v, bool) or not isinstance(v, int) or not lo <= v <= hi:
                raise Usage(f"{path}: {name} = {v!r}; it must be an integer in {lo}..={hi}")
            return v

        def choice(section, key, options):
            v, name = get(section, key)
            if v not in options:
                raise Usage(f"{path}: {name} = {v!r}; valid: {', '.join(options)}")
            return v

        self.scenario = choice(None, "scenario", ("flocking", "target", "hover"))
        self.agents = integer(None, "agents", 1, 2**32 - 1)
        self.seed = integer(None, "seed", 0, 2**63 - 1)
        self.v_max = number("robot", "v_max", positive=True)
        self.sensor_period = number("robot", "sensor_period", positive=True)
        self.neighbour_timeout = number("radio", "neighbour_timeout", nonneg=True)
        self.v_flock = number("flocking", "v_flock")
        self.repulsion = number("flocking", "repulsion")
        self.r0 = number("flocking", "r0")
        self.friction = number("flocking", "friction")
        self.r_min = number("flocking", "r_min", positive=True)
        self.arena_size = number("flocking", "arena_size", positive=True)
        self.shill = number("flocking", "shill")
        self.wall_width = number("flocking", "wall_width", positive=True)
        self.controller, _ = get("agent", "controller")
        self.mode = choice("clock", "mode", ("lockstep", "realtime", "free"))
        self.dt = number("clock", "dt", positive=True)
        self.speed = number("clock", "speed", positive=True)
        self.phase = choice("clock", "phase", ("sync", "random"))
        self.drift_ppm = number("clock", "drift_ppm", nonneg=True)
        self.jitter = number("clock", "jitter", nonneg=True)
        self.agent_timeout = number("clock", "agent_timeout", positive=True)
        self.dims = integer("space", "dims", 2, 3)
        # The controller: the paper's flocking one only (agent/src/controllers.rs: `paper`
        # is flocking for scenario = "flocking", target tracking for "target"/"hover").
        if self.controller == "paper" and self.scenario != "flocking":
            raise Usage(
                f"{path}: agent.controller = \"paper\" with scenario = \"{self.scenario}\" runs "
                "the target-tracking controller (Eq. 8-10); this program implements only the "
                "flocking controller (Eq. 2-7): use scenario = \"flocking\" or "
                "agent.controller = \"flocking\""
            )
        if self.controller not in ("paper", "flocking"):
            raise Usage(
                f"{path}: agent.controller = {self.controller!r}; this program implements only "
                "the paper's flocking controller (\"flocking\", or \"paper\" with scenario = "
                "\"flocking\")"
            )

    def sense_buffer(self):
        """limits::sense_buffer: the sense subscriber's buffer of this run."""
        if self.mode != "free":
            return SENSE_BUFFER
        period = self.sensor_period * (1.0 + self.drift_ppm * 1e-6)
        steps = math.ceil((period + 3.0 * self.jitter) / self.dt)
        steps = min(steps, FREE_SENSE_BUFFER_MAX)
        return min(max(steps + 4, 8), FREE_SENSE_BUFFER_MAX)

    def answered_notifiers(self):
        return self.agents + self.agents // 4 + 8


def load_config(run_dir):
    path = os.path.join(run_dir, "config.toml")
    try:
        with open(path, "rb") as f:
            text = f.read().decode("utf-8")
    except OSError as e:
        raise Usage(f"cannot read {path}: {e.strerror}") from None
    except UnicodeDecodeError as e:
        raise Usage(f"{path}: {e}") from None
    return parse_config(text, path)


def parse_config(text, source):
    """The run's configuration from the text of a config.toml (`source` names it in
    errors: its path, or the welcome that carried it)."""
    try:
        table = tomllib.loads(text)
    except tomllib.TOMLDecodeError as e:
        raise Usage(f"{source}: {e}") from None
    return RunConfig(table, source)


# ---------------------------------------------------------------------------------------
# Arguments: those of `swarm agent` (agent/src/process.rs, AgentArgs::parse), with the
# environment of `--agent-cmd` for what is not given.
# ---------------------------------------------------------------------------------------

RUN_ID = re.compile(r"[a-z0-9]*[a-z]([0-9]+)x[0-9a-f]+")


class Args:
    def __init__(self, argv):
        given = {}
        it = iter(argv)
        for a in it:
            if a in ("--run-dir", "--run-id", "--id", "--world-pid"):
                v = next(it, None)
                if v is None:
                    raise Usage(f"{a} needs a value")
                given[a] = v
            else:
                raise Usage(
                    f"unknown argument {a!r}; expected --run-dir DIR --run-id ID --id N "
                    "--world-pid PID (or --self-test)"
                )
        env = {
            "--run-dir": "SWARM_RUN_DIR",
            "--run-id": "SWARM_RUN_ID",
            "--id": "SWARM_AGENT_ID",
            "--world-pid": "SWARM_WORLD_PID",
        }
        for flag, var in env.items():
            if flag not in given and os.environ.get(var):
                given[flag] = os.environ[var]
        for flag, what in [("--run-dir", "DIR"), ("--run-id", "ID"), ("--id", "N"), ("--world-pid", "PID")]:
            if flag not in given:
                raise Usage(f"missing {flag} {what} (nor is ${env[flag]} set)")
        version = os.environ.get("SWARM_PROTOCOL_VERSION")
        if version is not None and version != str(PROTOCOL_VERSION):
            raise Usage(
                f"the supervisor speaks protocol version {version} (SWARM_PROTOCOL_VERSION); "
                f"this program speaks {PROTOCOL_VERSION}"
            )
        self.run_dir = given["--run-dir"]
        self.run_id = given["--run-id"]
        m = RUN_ID.fullmatch(self.run_id)
        if len(self.run_id) > 40 or not m or int(m.group(1)) > 2**32 - 1:
            raise Usage(f"bad run id {self.run_id!r}: expected <namespace><pid>x<hex>, e.g. sw4242x1a2b")
        self.id = self.unsigned("--id", given["--id"])
        self.world_pid = self.unsigned("--world-pid", given["--world-pid"])

    @staticmethod
    def unsigned(flag, v):
        if not v.isdigit() or int(v) > 2**32 - 1:
            raise Usage(f"{flag}: {v!r} is not an unsigned 32-bit integer")
        return int(v)


REMOTE_USAGE = (
    "flocking_agent.py --connect tcp/HOST:PORT --run RUN --id K --token-file FILE "
    "[--zenoh-config FILE]"
)


class RemoteArgs:
    """The arguments of a remote agent, those of `swarm agent --connect`
    (common/remote/src/connect_args.rs, common/ipc/src/endpoint.rs): the four of the line
    `swarm run --remote` prints, in any order, and optionally `--zenoh-config FILE` (a
    zenoh configuration file: TLS, routers, ...); nothing else, no environment."""

    def __init__(self, argv):
        def usage(what):
            return Usage(f"{what}; usage: {REMOTE_USAGE}")

        given = {}
        it = iter(argv)
        for a in it:
            if a not in ("--connect", "--run", "--id", "--token-file", "--zenoh-config"):
                raise usage(f"unknown argument {json.dumps(a)}")
            v = next(it, None)
            if v is None:
                raise usage(f"{a} needs a value")
            given[a] = v
        for flag, what in [
            ("--connect", "tcp/HOST:PORT"),
            ("--run", "RUN"),
            ("--id", "K"),
            ("--token-file", "FILE"),
        ]:
            if flag not in given:
                raise usage(f"missing {flag} {what}")
        self.connect = self.endpoint(given["--connect"], usage)
        self.run_id = given["--run"]
        m = RUN_ID.fullmatch(self.run_id)
        if len(self.run_id) > 40 or not m or int(m.group(1)) > 2**32 - 1:
            raise usage(f"--run: run id {json.dumps(self.run_id)} is not of the form <namespace><pid>x<hex>")
        v = given["--id"]
        if not (v.isascii() and v.isdigit()) or int(v) > 2**32 - 1:
            raise usage(f"--id {json.dumps(v)}: not an agent id (0, 1, 2, …)")
        self.id = int(v)
        self.token_file = given["--token-file"]
        self.zenoh_config = given.get("--zenoh-config")

    @staticmethod
    def endpoint(s, usage):
        """tcp/HOST:PORT or tls/HOST:PORT, HOST an address, [an IPv6 address] or a name."""
        e, q = "e.g. tcp/127.0.0.1:7447", json.dumps(s)
        transport = s[:4]
        if transport not in ("tcp/", "tls/"):
            raise usage(
                f"--connect {q}: only tcp and tls endpoints are built in; give tcp/HOST:PORT ({e}) or tls/HOST:PORT"
            )
        host, sep, port = s[len(transport) :].rpartition(":")
        if not sep or not host or host == "[]" or "/" in host:
            raise usage(
                f"--connect {q}: no HOST:PORT after the transport; give tcp/HOST:PORT, {e} (IPv6: tcp/[::1]:7447)"
            )
        if not (port.isascii() and port.isdigit()) or not 1 <= int(port) <= 65535:
            raise usage(f"--connect {q}: the port must be a number from 1 to 65535, {e}")
        return f"{transport}{host}:{int(port)}"

    def token(self):
        """The run's token: the token file's first line, trimmed (common/remote/src/token.rs)."""
        try:
            with open(self.token_file, encoding="utf-8") as f:
                token = f.readline().strip()
        except (OSError, UnicodeDecodeError) as e:
            raise Refused(f"cannot read the token file {self.token_file}: {getattr(e, 'strerror', e)}") from None
        if not token:
            raise Refused(f"the token file {self.token_file} is empty")
        return token


# ---------------------------------------------------------------------------------------
# Processes, signals and the monotonic clock.
# ---------------------------------------------------------------------------------------

LIBC = ctypes.CDLL(None, use_errno=True)
PR_SET_PDEATHSIG = 1
PR_SET_TIMERSLACK = 29
CLOCK_MONOTONIC = 1
TIMER_ABSTIME = 1
EINTR = 4

INTERRUPTED = False


def on_signal(_signum, _frame):
    global INTERRUPTED
    INTERRUPTED = True


def install_signals():
    signal.signal(signal.SIGINT, on_signal)
    signal.signal(signal.SIGTERM, on_signal)


def die_with_parent():
    """SIGTERM when the parent dies (as common/ipc/src/process.rs), exit if it is gone."""
    LIBC.prctl(PR_SET_PDEATHSIG, signal.SIGTERM, 0, 0, 0)
    if os.getppid() == 1:
        sys.exit(1)


def process_alive(pid):
    try:
        os.kill(pid, 0)
    except ProcessLookupError:
        return False
    except PermissionError:
        return True
    return True


def monotonic_ns():
    return time.clock_gettime_ns(time.CLOCK_MONOTONIC)


class Timespec(ctypes.Structure):
    _fields_ = [("tv_sec", ctypes.c_long), ("tv_nsec", ctypes.c_long)]


def sleep_until(deadline_ns):
    """clock_nanosleep(CLOCK_MONOTONIC, TIMER_ABSTIME): False if a signal woke it first."""
    ts = Timespec(deadline_ns // 1_000_000_000, deadline_ns % 1_000_000_000)
    return LIBC.clock_nanosleep(CLOCK_MONOTONIC, TIMER_ABSTIME, ctypes.byref(ts), None) != EINTR


class Epoch:
    """common/ipc/src/timer.rs: simulated time t fell at monotonic ns; `speed` simulated
    seconds per wall second."""

    def __init__(self, ns, t, speed):
        self.ns, self.t, self.speed = ns, t, speed

    def wall_of(self, t):
        x = (t - self.t) / self.speed * 1e9
        ns = math.floor(x)
        if x - ns >= 0.5:  # f64::round: half away from zero
            ns += 1
        if ns <= 0:
            return self.ns
        return min(self.ns + ns, U64)

    def sim_of(self, now_ns):
        return self.t + (float(now_ns) - float(self.ns)) * 1e-9 * self.speed


# ---------------------------------------------------------------------------------------
# The agent's ports (agent/src/ports.rs, common/ipc/src/services.rs, run.rs).
# ---------------------------------------------------------------------------------------


def iceoryx_config(iox2, run_id):
    """common/ipc/src/run.rs `iceoryx_config`: the run's prefix and root, dead-node
    cleanup off, expired-connection buffer 2, everything else iceoryx2's defaults."""
    cfg = iox2.config.default()
    cfg.global_cfg.prefix = iox2.FileName.new(f"{run_id}_")
    cfg.global_cfg.root_path = iox2.Path.new(f"/dev/shm/{run_id}_root/")
    cfg.global_cfg.node.cleanup_dead_nodes_on_creation = False
    cfg.global_cfg.node.cleanup_dead_nodes_on_destruction = False
    cfg.global_cfg.service.cleanup_dead_nodes_on_open = False
    cfg.defaults.publish_subscribe.subscriber_expired_connection_buffer = 2
    return cfg


def opened(what, make):
    try:
        return make()
    except Exception as e:  # the bindings raise one exception class per error enum
        raise Failure(f"cannot open {what}: {type(e).__name__}: {e}") from None


class Ports:
    """Sense subscriber, command publisher, wake listener, answered notifier and, in free
    mode, the reader of this agent's entry of the fixes blackboard."""

    # A local agent never says hello again by itself: the world's REJOIN flag tells it.
    rejoin_after = None

    def __init__(self, iox2, node, agent_id, cfg, world_pid):
        self.iox2 = iox2
        self.world_pid = world_pid
        name = iox2.ServiceName.new
        buffer = cfg.sense_buffer()
        sense = opened(
            f"the sense service of agent {agent_id}",
            lambda: node.service_builder(name(f"swarm/agent/{agent_id}/sense"))
            .publish_subscribe(iox2.Slice[RadioMsg])
            .user_header(SenseHeader)
            .max_publishers(SENSE_PUBLISHERS)
            .max_subscribers(SENSE_SUBSCRIBERS)
            .max_nodes(PER_AGENT_NODES)
            .subscriber_max_buffer_size(buffer)
            .history_size(0)
            .enable_safe_overflow(True)
            .open(),
        )
        self.sense = opened(
            "a subscriber of my sense service",
            lambda: sense.subscriber_builder().buffer_size(buffer).create(),
        )
        command = opened(
            f"the command service of agent {agent_id}",
            lambda: node.service_builder(name(f"swarm/agent/{agent_id}/command"))
            .publish_subscribe(Command)
            .max_publishers(COMMAND_PUBLISHERS)
            .max_subscribers(COMMAND_SUBSCRIBERS)
            .max_nodes(PER_AGENT_NODES)
            .subscriber_max_buffer_size(COMMAND_BUFFER)
            .history_size(0)
            .enable_safe_overflow(True)
            .open(),
        )
        self.command = opened(
            "a publisher on my command service (another process holds it?)",
            lambda: command.publisher_builder()
            .backpressure_strategy(iox2.BackpressureStrategy.DiscardData)
            .create(),
        )
        wake = opened(
            f"the wake event of agent {agent_id}",
            lambda: node.service_builder(name(f"swarm/agent/{agent_id}/wake"))
            .event()
            .max_notifiers(WAKE_NOTIFIERS)
            .max_listeners(WAKE_LISTENERS)
            .max_nodes(PER_AGENT_NODES)
            .open(),
        )
        self.wake = opened("a listener on my wake event", lambda: wake.listener_builder().create())
        notifiers = cfg.answered_notifiers()
        answered = opened(
            "the answered event",
            lambda: node.service_builder(name("swarm/answered"))
            .event()
            .max_notifiers(notifiers)
            .max_listeners(1)
            .max_nodes(notifiers + 2)
            .event_id_max_value(cfg.agents)
            .open(),
        )
        self.answered = opened(
            "a notifier on the answered event",
            lambda: answered.notifier_builder().default_event_id(iox2.EventId.new(agent_id)).create(),
        )
        self.services = [sense, command, wake, answered]
        self.fix_entry = None
        self.fix_reader = None
        if cfg.mode == "free":
            readers = notifiers  # limits::fixes_readers
            fixes = opened(
                "the fixes blackboard",
                lambda: node.service_builder(name("swarm/fixes"))
                .blackboard_opener(ctypes.c_uint32)
                .max_readers(readers)
                .max_nodes(readers + 2)
                .open(),
            )
            self.fix_reader = opened("a reader of the fixes blackboard", lambda: fixes.reader_builder().create())
            self.fix_entry = opened(
                "my entry of the fixes blackboard",
                lambda: self.fix_reader.entry(ctypes.c_uint32(agent_id), Fix),
            )
            self.services.append(fixes)

    def send(self, c):
        """Publishes a command and notifies the world (lockstep, realtime, hellos)."""
        self.publish(c)
        self.answered.notify()

    def publish(self, c):
        """Publishes a command without notifying anyone (free mode)."""
        self.command.send_copy(c)

    def wait(self, seconds):
        """Blocks on the wake event for at most `seconds`. A signal ends the wait early
        (SIGCONT after a stop, SIGTERM): the caller looks at its flags and samples, as
        our agent ignores how its wait ended."""
        try:
            self.wake.timed_wait(self.iox2.Duration.from_secs_f64(seconds))
        except self.iox2.ListenerWaitError:
            pass

    def receive(self):
        """The next sense sample as (header tuple, [message tuples]), or None."""
        sample = self.sense.receive()
        if sample is None:
            return None
        h = SENSE_HEADER_FMT.unpack(ctypes.string_at(sample.user_header_ptr, SENSE_HEADER_FMT.size))
        # The slice's length: n_msgs of the header (the bindings' own count is reported
        # to be in bytes), never more than the sample holds.
        n = min(h[14], sample.header.number_of_elements)
        raw = ctypes.string_at(sample.payload_ptr, n * RADIO_MSG_FMT.size) if n else b""
        sample.delete()
        return h, list(RADIO_MSG_FMT.iter_unpack(raw))

    def fix(self):
        """A consistent copy of this agent's fix."""
        return self.fix_entry.get().decode_as(Fix)

    def local_ns(self, world_ns):
        """A time on the world's CLOCK_MONOTONIC on this one's: the same machine's."""
        return world_ns

    def check_world(self):
        """Raises Failure when the world's process is gone."""
        if not process_alive(self.world_pid):
            raise Failure(f"the world (pid {self.world_pid}) is gone")

    def close(self):
        for port in (self.fix_reader, self.answered, self.wake, self.command, self.sense):
            if port is not None:
                port.delete()
        self.fix_entry = None
        self.services = []


# ---------------------------------------------------------------------------------------
# The zenoh transport (`--connect`; docs/AGENT_PROTOCOL.md §10, common/remote/src/): the
# same payload bytes as over iceoryx2, on the run's key expressions, through the bridge
# that `swarm run --remote` starts beside the world.
# ---------------------------------------------------------------------------------------

# common/remote/src/remote_agent/: how long a remote agent tries to reach its world (to
# be admitted, and again while the world's token is gone), how long one hello waits for
# its answer, and the silence after which a flying lockstep/realtime agent says hello
# again (at least; 2 x clock.agent_timeout when longer).
JOIN_WAIT_S = 30.0
HELLO_WAIT_S = 2.0
REJOIN_AFTER_MIN_S = 2.0
# The clock exchange (clock_sync.rs): exchanges at admission (and the window the estimate
# follows), the period after it, and how long one exchange waits for its reply.
CLOCK_WINDOW = 8
CLOCK_PERIOD_S = 1.0
CLOCK_WAIT_S = 1.0
CLOCK_QUERY_FMT = struct.Struct("<Q")  # t1
CLOCK_QUERY_LAST_FMT = struct.Struct("<QQq")  # t1, the previous exchange's rtt, offset
CLOCK_REPLY_FMT = struct.Struct("<QQQ")  # t1, t2, t3
I64_MIN, I64_MAX = -(1 << 63), (1 << 63) - 1


def zenoh_key(run_id, agent_id, what):
    """common/remote/src/keys.rs: `swarm/<run id>/agent/<id>/<what>`."""
    return f"swarm/{run_id}/agent/{agent_id}/{what}"


def import_zenoh():
    try:
        import zenoh
    except ImportError as e:
        raise Failure(
            f"cannot import the zenoh Python bindings ({e}): "
            "pip install -r examples/python/requirements.txt"
        ) from None
    return zenoh


def zenoh_client_config(zenoh, endpoint, path):
    """common/remote/src/session.rs `client_config`: a client of `endpoint` only that does
    not scout (no multicast, no gossip) and retries a lost link every 250 ms to 1 s; with a
    zenoh configuration file `path`, what the file sets to other than zenoh's default is
    the file's. A file zenoh cannot read is bad input naming it."""
    ours = [
        ("scouting/multicast/enabled", "false"),
        ("scouting/gossip/enabled", "false"),
        ("connect/retry", "{period_init_ms: 250, period_max_ms: 1000, period_increase_factor: 2}"),
    ]
    default = zenoh.Config()
    if path is None:
        c = zenoh.Config()
    else:
        try:
            c = zenoh.Config.from_file(path)
        except Exception as e:  # zenoh.ZError, or the OS's
            raise Refused(f"the zenoh configuration file {path}: {e}") from None
    for key, value in ours:
        if path is None or c.get_json(key) == default.get_json(key):
            c.insert_json5(key, value)
    c.insert_json5("mode", '"client"')
    c.insert_json5("connect/endpoints", json.dumps([endpoint]))
    return c


def join(zenoh, config, args, token):
    """Connects and is admitted (common/remote/src/remote_agent.rs `join`): the hello query
    with its JSON, retried while nothing answers, up to JOIN_WAIT_S; a refusal is final.
    Returns (session, session key, config.toml text), or None when interrupted."""
    hello = json.dumps(
        {"protocol": PROTOCOL_VERSION, "run": args.run_id, "agent": args.id, "token": token}
    ).encode()
    key = zenoh_key(args.run_id, args.id, "hello")
    started = time.monotonic()

    def waiting():
        return time.monotonic() - started < JOIN_WAIT_S and not INTERRUPTED

    while waiting():
        try:
            session = zenoh.open(config)
        except zenoh.ZError:
            time.sleep(0.25)  # nothing listens there yet
            continue
        try:
            while True:
                for reply in session.get(key, payload=hello, timeout=HELLO_WAIT_S):
                    if reply.ok is None:
                        reason = reply.err.payload.to_bytes().decode("utf-8", "replace")
                        raise Refused(f"the world at {args.connect} refused my hello: {reason}")
                    try:
                        w = json.loads(reply.ok.payload.to_bytes())
                        welcome = (w["session"], w["config"])
                    except (ValueError, TypeError, KeyError):
                        welcome = None
                    if welcome is None or not all(isinstance(x, str) for x in welcome):
                        raise Failure("a malformed welcome from the world")
                    return (session, *welcome)
                # Connected, but no bridge answered yet (the world is still starting).
                if not waiting():
                    break
                time.sleep(0.1)
        except zenoh.ZError as e:
            session.close()
            raise Failure(f"cannot send my hello: {e}") from None
        except Failure:
            session.close()
            raise
        session.close()
    if INTERRUPTED:
        return None
    raise Failure(
        f"no world of run {args.run_id} answered at {args.connect} within "
        f"{time.monotonic() - started:.0f} s (is `swarm run --remote` running, with this --listen?)"
    )


def clock_sample(t1, t2, t3, t4):
    """clock_sync.rs `ClockSample::from_timestamps`: (rtt, offset) in ns, the offset the
    world's clock minus this one's; a negative rtt counts as 0, the offset is floored."""
    rtt = (t4 - t1) - (t3 - t2)
    offset = ((t2 - t1) + (t3 - t4)) // 2
    return min(max(rtt, 0), U64), min(max(offset, I64_MIN), I64_MAX)


class ClockSync:
    """The four-timestamp exchange on `agent/<i>/clock` (NTP style, remote_agent/
    clock_client.rs): CLOCK_WINDOW exchanges at admission, then one every CLOCK_PERIOD_S
    on a thread of its own (a tick never waits for one); the estimate is the offset of the
    smallest-rtt sample of the last CLOCK_WINDOW (0 before any). Each query carries the
    previous exchange's result, for the world's record, and the session key as its
    attachment (without it, no answer)."""

    def __init__(self, session, key, attachment):
        self.session, self.key, self.attachment = session, key, attachment
        self.window = deque(maxlen=CLOCK_WINDOW)
        self.last = None
        self.lock = threading.Lock()
        self.stop = threading.Event()
        self.thread = None

    def exchange(self):
        """One exchange; its sample goes into the window and, once, with the next query.
        False when no valid reply came within CLOCK_WAIT_S."""
        last, self.last = self.last, None
        t1 = monotonic_ns()
        if last is None:
            query = CLOCK_QUERY_FMT.pack(t1)
        else:
            query = CLOCK_QUERY_LAST_FMT.pack(t1, *last)
        for reply in self.session.get(
            self.key, payload=query, attachment=self.attachment, timeout=CLOCK_WAIT_S
        ):
            t4 = monotonic_ns()
            if reply.ok is None:
                continue
            b = reply.ok.payload.to_bytes()
            if len(b) != CLOCK_REPLY_FMT.size:
                continue
            r1, t2, t3 = CLOCK_REPLY_FMT.unpack(b)
            if r1 != t1:
                continue  # a reply to another query (an earlier one, late)
            self.last = clock_sample(t1, t2, t3, t4)
            with self.lock:
                self.window.append(self.last)
            return True
        return False

    def admit(self):
        """The admission's exchanges, up to the first lost one (the estimate is then 0,
        the two clocks taken as one, until an exchange succeeds), then one a period."""
        for _ in range(CLOCK_WINDOW):
            if not self.exchange():
                break
        self.thread = threading.Thread(target=self.every_period, name="clock", daemon=True)
        self.thread.start()

    def every_period(self):
        while not self.stop.wait(CLOCK_PERIOD_S):
            try:
                self.exchange()
            except Exception:  # the session is closing or the link is down: try again
                pass

    def offset_ns(self):
        with self.lock:
            if not self.window:
                return 0
            # min keeps the first of equals, as min_by_key.
            return min(self.window, key=lambda s: s[0])[1]

    def close(self):
        self.stop.set()
        if self.thread is not None:
            self.thread.join()


def decode_sense(b):
    """common/remote/src/wire.rs `decode_sense`: the header tuple and the messages the
    payload holds (a 112-byte header, then whole 72-byte messages)."""
    if len(b) < SENSE_HEADER_FMT.size or (len(b) - SENSE_HEADER_FMT.size) % RADIO_MSG_FMT.size:
        raise Failure(
            f"a malformed message from the world: a sense sample of {len(b)} bytes "
            "(a 112-byte header and 72 bytes per radio message)"
        )
    h = SENSE_HEADER_FMT.unpack_from(b)
    return h, list(RADIO_MSG_FMT.iter_unpack(memoryview(b)[SENSE_HEADER_FMT.size :]))


class ZenohPorts:
    """The transport of a remote agent, with the interface of `Ports`
    (common/remote/src/remote_agent/: lockstep.rs, free_link.rs, world_watch.rs): its
    sense samples (in free mode its inbox) from `agent/<i>/sense`, its fix (free mode)
    from `agent/<i>/fix`, its commands put on `agent/<i>/command` with the session key
    as the attachment (the bridge notifies the world as the agent would; in free mode
    dropped rather than waited for when the link is congested, but for a hello), the
    world's liveliness token `world` watched by a subscriber (gone for JOIN_WAIT_S: the
    world is gone; less: a cut link, waited out), and the clock exchange that puts the
    world's epoch on this machine's clock. The subscribers' callbacks (zenoh's threads)
    only queue the payloads; they are decoded on the caller's thread."""

    def __init__(self, zenoh, session, args, session_key, cfg):
        self.zenoh = zenoh
        self.session = session
        self.run_id, self.id = args.run_id, args.id
        self.free = cfg.mode == "free"
        # Lockstep and realtime: say hello again after this long without a sample.
        self.rejoin_after = None if self.free else max(REJOIN_AFTER_MIN_S, 2.0 * cfg.agent_timeout)
        self.attachment = session_key.encode()
        self.command_key = zenoh_key(self.run_id, self.id, "command")
        self.cond = threading.Condition()
        # The subscriber's buffer of the iceoryx2 service: the newest, up to its size.
        self.inbox = deque(maxlen=cfg.sense_buffer())
        self.fix_bytes = None
        self.fix_new = False
        self.world_alive, self.world_since = False, time.monotonic()
        self.ports = []
        self.clock = ClockSync(session, zenoh_key(self.run_id, self.id, "clock"), self.attachment)
        try:
            cb = zenoh.handlers.Callback
            self.ports.append(
                session.liveliness().declare_subscriber(
                    f"swarm/{self.run_id}/world", cb(self.on_world), history=True
                )
            )
            self.ports.append(
                session.declare_subscriber(zenoh_key(self.run_id, self.id, "sense"), cb(self.on_sense))
            )
            if self.free:
                self.ports.append(
                    session.declare_subscriber(zenoh_key(self.run_id, self.id, "fix"), cb(self.on_fix))
                )
            cc = zenoh.CongestionControl
            self.command = session.declare_publisher(
                self.command_key,
                congestion_control=cc.DROP if self.free else cc.BLOCK,
                express=True,
            )
            self.ports.append(self.command)
            self.clock.admit()
        except zenoh.ZError as e:
            self.close()
            raise Failure(f"cannot declare my zenoh ports: {e}") from None

    def on_sense(self, sample):
        b = sample.payload.to_bytes()
        with self.cond:
            self.inbox.append(b)
            self.cond.notify()

    def on_fix(self, sample):
        b = sample.payload.to_bytes()
        if len(b) != ctypes.sizeof(Fix):
            return  # not a fix: the last one stays
        with self.cond:
            self.fix_bytes, self.fix_new = b, True
            self.cond.notify()

    def on_world(self, sample):
        alive = sample.kind == self.zenoh.SampleKind.PUT
        with self.cond:
            if alive != self.world_alive:
                self.world_alive, self.world_since = alive, time.monotonic()

    def send(self, c):
        """Puts a command that must arrive (lockstep, realtime, a hello): it waits for room
        on a congested link. The bridge notifies the world."""
        try:
            if self.free:
                self.session.put(
                    self.command_key,
                    bytes(c),
                    attachment=self.attachment,
                    congestion_control=self.zenoh.CongestionControl.BLOCK,
                    express=True,
                )
            else:
                self.command.put(bytes(c), attachment=self.attachment)
        except self.zenoh.ZError as e:
            raise Failure(f"cannot send a command: {e}") from None

    def publish(self, c):
        """Puts a command of free mode (the bridge notifies nobody)."""
        try:
            self.command.put(bytes(c), attachment=self.attachment)
        except self.zenoh.ZError as e:
            raise Failure(f"cannot send a command: {e}") from None

    def wait(self, seconds):
        """Blocks for at most `seconds` until a sense sample is there (lockstep, realtime)
        or a new fix came (free mode: the inbox waits for the tick)."""
        with self.cond:
            if not (self.fix_new if self.free else self.inbox):
                self.cond.wait(seconds)

    def receive(self):
        """The next sense sample as (header tuple, [message tuples]), or None. A malformed
        one fails the agent in lockstep and realtime; in free mode it is ignored."""
        while True:
            with self.cond:
                if not self.inbox:
                    return None
                b = self.inbox.popleft()
            try:
                return decode_sense(b)
            except Failure as e:
                if not self.free:
                    raise
                print(f"flocking_agent.py {self.id}: ignoring an inbox sample: {e}", file=sys.stderr)

    def fix(self):
        """The newest fix the world put (free mode), or a zero one (no epoch) before any."""
        with self.cond:
            b, self.fix_new = self.fix_bytes, False
        return Fix() if b is None else Fix.from_buffer_copy(b)

    def local_ns(self, world_ns):
        """A time on the world's CLOCK_MONOTONIC on this one's: world − offset."""
        return min(max(world_ns - self.clock.offset_ns(), 0), U64)

    def world_reachable(self):
        with self.cond:
            return self.world_alive

    def check_world(self):
        """Raises WorldGone once the world's token has been gone for JOIN_WAIT_S."""
        with self.cond:
            alive, since = self.world_alive, self.world_since
        if not alive and time.monotonic() - since >= JOIN_WAIT_S:
            raise WorldGone(f"the world of run {self.run_id} is gone")

    def close(self):
        self.clock.close()
        for port in reversed(self.ports):
            try:
                port.undeclare()
            except Exception:
                pass
        self.ports = []


# ---------------------------------------------------------------------------------------
# Lockstep and realtime (agent/src/process.rs): answer every sample, notify the world.
# ---------------------------------------------------------------------------------------


def run_lockstep(args, cfg, ports):
    agent = Agent(args.id, cfg)
    ports.send(agent.hello())
    # The last sample (or hello), once flying: before the first sample the world may wait
    # for the others to join as long as it likes.
    heard = None
    while True:
        if INTERRUPTED:
            return 0
        ports.wait(WAKE_WAIT_S)
        got = False
        while True:
            s = ports.receive()
            if s is None:
                break
            got = True
            heard = time.monotonic()
            h, msgs = s
            flags = h[15]
            if flags & SENSE_FLAG_SHUTDOWN:
                return 0
            if flags & SENSE_FLAG_REJOIN:
                # The world put this robot on failsafe: start over on a clean slate.
                agent = Agent(args.id, cfg)
                ports.send(agent.hello())
                continue
            c = agent.on_sense(h, msgs)
            if isinstance(c, str):
                print(f"flocking_agent.py {args.id}: ignoring a sense sample: {c}", file=sys.stderr)
            else:
                ports.send(c)
        if not got:
            ports.check_world()
            quiet = ports.rejoin_after
            if quiet is not None and heard is not None and time.monotonic() - heard >= quiet:
                # Over a network (the link cut, the REJOIN sample lost with it): a hello
                # is always accepted.
                print(
                    f"flocking_agent.py {args.id}: no sense sample for {quiet:.0f} s (the world "
                    f"{'is there' if ports.world_reachable() else 'is out of reach'}): joining again",
                    file=sys.stderr,
                )
                agent = Agent(args.id, cfg)
                ports.send(agent.hello())
                heard = time.monotonic()


# ---------------------------------------------------------------------------------------
# Free mode (agent/src/free.rs): own timer, fixes blackboard, inbox; nobody notified.
# ---------------------------------------------------------------------------------------


class FreeAgent:
    def __init__(self, args, cfg, ports):
        self.args, self.cfg, self.ports = args, cfg, ports
        self.agent = Agent(args.id, cfg)
        self.seq = 0
        self.rejoin = ports.fix().rejoin
        self.epoch_ns = 0
        self.msgs = []
        self.last_world_check = monotonic_ns()

    def world_gone(self):
        now = monotonic_ns()
        if now - self.last_world_check >= WORLD_CHECK_NS:
            self.last_world_check = now
            self.ports.check_world()

    def drain_inbox(self, keep):
        """Takes every inbox sample; their messages into msgs if keep, else dropped.
        False: a sample said the run is over."""
        if not keep:
            self.msgs = []
        while True:
            s = self.ports.receive()
            if s is None:
                return True
            h, msgs = s
            if h[15] & SENSE_FLAG_SHUTDOWN:
                return False
            if h[0] != PROTOCOL_VERSION or h[1] != self.args.id:
                print(
                    f"flocking_agent.py {self.args.id}: ignoring an inbox sample for agent "
                    f"{h[1]} (version {h[0]})",
                    file=sys.stderr,
                )
                continue
            if keep:
                self.msgs.extend(msgs)

    def hello(self):
        """Says hello with a fresh controller and waits for the epoch; returns (epoch,
        first tick), or None when the run is over."""
        self.agent = Agent(self.args.id, self.cfg)
        self.seq = 0
        self.ports.send(self.agent.hello())
        while True:
            fix = self.ports.fix()
            if fix.flags & SENSE_FLAG_SHUTDOWN or INTERRUPTED:
                return None
            if fix.epoch_ns != 0:
                # The world's epoch on this agent's clock (over zenoh: by the offset).
                self.epoch_ns = fix.epoch_ns
                epoch = Epoch(self.ports.local_ns(fix.epoch_ns), fix.epoch_t, self.cfg.speed)
                self.rejoin = fix.rejoin
                now = epoch.sim_of(monotonic_ns())
                first = self.agent.clock.first_tick()
                if first < now:
                    # Joining mid-run: the ticks that passed are gone.
                    first = self.agent.clock.next_tick(now)
                if not self.drain_inbox(False):
                    return None
                return epoch, first
            self.world_gone()
            self.ports.wait(WAKE_WAIT_S)

    def fly(self):
        started = self.hello()
        if started is None:
            return 0
        epoch, nxt = started
        while True:
            # The clock offset's estimate follows the exchanges (the same clock: no change).
            epoch.ns = self.ports.local_ns(self.epoch_ns)
            deadline = epoch.wall_of(nxt)
            if not sleep_until(deadline):
                if INTERRUPTED:
                    return 0
                continue
            woke = monotonic_ns()
            if INTERRUPTED:
                return 0
            fix = self.ports.fix()
            if fix.flags & SENSE_FLAG_SHUTDOWN:
                return 0
            if fix.rejoin != self.rejoin:
                # The world put this robot on failsafe: start over on a clean slate.
                started = self.hello()
                if started is None:
                    return 0
                epoch, nxt = started
                continue
            if not self.drain_inbox(True):
                return 0
            index = self.agent.clock.k
            self.seq += 1
            now = f64_max(epoch.sim_of(woke), nxt)
            h = (
                (PROTOCOL_VERSION, self.args.id, self.seq, fix.step, now)
                + tuple(fix.pos)
                + tuple(fix.vel)
                + tuple(fix.target)
                + (len(self.msgs), 0)
            )
            c = self.agent.on_sense(h, self.msgs)
            if isinstance(c, str):
                print(f"flocking_agent.py {self.args.id}: ignoring a fix: {c}", file=sys.stderr)
                self.seq -= 1
                nxt = self.agent.clock.next_tick(now)
            else:
                # The broadcast carries the fix's own time, not the tick's.
                c.broadcast.stamp = f64_min(fix.t, now)
                c.wake_late_ns = max(woke - deadline, 0)
                c.skipped_ticks = max(self.agent.clock.k - index - 1, 0)
                nxt = c.next_tick
                c.compute_ns = max(monotonic_ns() - woke, 0)
                self.ports.publish(c)
            self.msgs = []
            self.world_gone()


# ---------------------------------------------------------------------------------------
# Checks without a world (`--self-test`), compared against the Rust crates by the tests
# (tests/tests/integration/e2e/python.rs). Every float travels as its 64-bit pattern.
# ---------------------------------------------------------------------------------------


def self_test(argv):
    """--self-test state SEED STREAM ID: the state of stream (SEED, STREAM, ID) as seeded.
    --self-test u64|f64|normal SEED STREAM ID N: N draws of stream (SEED, STREAM, ID)
    (next_u64, random::<f64>() bits, StandardNormal bits), one per line.
    --self-test sizes: each wire type's name, size and alignment.
    --self-test script: reads {"config": PATH, "id": I, "ticks": [...]} on stdin and
    prints, per line, the hello's next_tick and then each tick's Command (or refusal);
    a tick is {"rejoin": true} (a fresh agent and its hello) or {"seq", "step", "t",
    "pos", "vel", "target", "msgs": [[sender, sent_at, arrived_at, x, y, z, vx, vy, vz]]}."""
    if argv[:1] == ["sizes"]:
        for t in (RadioMsg, SenseHeader, Broadcast, Command, Fix):
            print(t.type_name(), ctypes.sizeof(t), ctypes.alignment(t))
        return 0
    if len(argv) == 4 and argv[0] == "state":
        print(*stream(*map(int, argv[1:])).s)
        return 0
    if len(argv) == 5 and argv[0] in ("u64", "f64", "normal"):
        kind, seed, which, agent_id, n = argv[0], *map(int, argv[1:])
        rng = stream(seed, which, agent_id)
        for _ in range(n):
            if kind == "u64":
                print(rng.next_u64())
            elif kind == "f64":
                print(bits_of(rng.random_f64()))
            else:
                print(bits_of(standard_normal(rng)))
        return 0
    if argv == ["script"]:
        req = json.load(sys.stdin)
        cfg = load_config(os.path.dirname(req["config"]) or ".")
        agent_id = req["id"]
        f = f64_from_bits

        def hello(agent):
            print(json.dumps({"hello": bits_of(agent.hello().next_tick)}))

        agent = Agent(agent_id, cfg)
        hello(agent)
        for tick in req["ticks"]:
            if tick.get("rejoin"):
                agent = Agent(agent_id, cfg)
                hello(agent)
                continue
            h = (
                tick.get("version", PROTOCOL_VERSION),
                tick.get("agent", agent_id),
                tick["seq"],
                tick["step"],
                f(tick["t"]),
                *map(f, tick["pos"]),
                *map(f, tick["vel"]),
                *map(f, tick["target"]),
                len(tick["msgs"]),
                0,
            )
            msgs = [(m[0], *map(f, m[1:])) for m in tick["msgs"]]
            c = agent.on_sense(h, msgs)
            if isinstance(c, str):
                print(json.dumps({"refused": c}))
                continue
            b = c.broadcast
            print(
                json.dumps(
                    {
                        "seq": c.seq,
                        "desired_vel": [bits_of(x) for x in c.desired_vel],
                        "next_tick": bits_of(c.next_tick),
                        "pos": [bits_of(x) for x in b.pos],
                        "vel": [bits_of(x) for x in b.vel],
                        "stamp": bits_of(b.stamp),
                        "enabled": b.enabled,
                        "tick_at": bits_of(c.tick_at),
                        "neighbours": [n[0] for n in agent.table.entries],
                    }
                )
            )
        return 0
    raise Usage(
        "--self-test takes: sizes | state SEED STREAM ID | u64|f64|normal SEED STREAM ID N "
        "| script (JSON on stdin)"
    )


# ---------------------------------------------------------------------------------------
# Entry point.
# ---------------------------------------------------------------------------------------


def fly(args, cfg, ports):
    """The agent's life on either transport, to its exit code."""
    if cfg.mode == "free":
        # The timer's lateness is what free mode measures: no slack (timer.rs).
        LIBC.prctl(PR_SET_TIMERSLACK, 1, 0, 0, 0)
        return FreeAgent(args, cfg, ports).fly()
    return run_lockstep(args, cfg, ports)


def run(args, cfg):
    try:
        import iceoryx2 as iox2
    except ImportError as e:
        raise Failure(
            f"cannot import the iceoryx2 Python bindings ({e}): "
            "pip install -r examples/python/requirements.txt"
        ) from None
    check_wire_sizes()
    iox2.set_log_level(iox2.LogLevel.Error)
    node = opened(
        f"my iceoryx2 node agent-{args.id}",
        lambda: iox2.NodeBuilder.new()
        .name(iox2.NodeName.new(f"agent-{args.id}"))
        .signal_handling_mode(iox2.SignalHandlingMode.Disabled)
        .config(iceoryx_config(iox2, args.run_id))
        .create(iox2.ServiceType.Ipc),
    )
    ports = Ports(iox2, node, args.id, cfg, args.world_pid)
    try:
        return fly(args, cfg, ports)
    except (iox2.ReceiveError, iox2.SendError, iox2.LoanError, iox2.NotifierNotifyError) as e:
        # What our agent reports as "cannot receive a sense sample", "cannot send a
        # command", "cannot notify the world": the world's side of a port is gone.
        raise Failure(f"iceoryx2: {type(e).__name__}: {e}") from None
    finally:
        ports.close()
        del node


def run_remote(args):
    """A remote agent: admitted by the world's bridge over zenoh, configured by its
    welcome, then the same life as over iceoryx2 (common/remote/src/remote_agent.rs)."""
    token = args.token()
    zenoh = import_zenoh()
    check_wire_sizes()
    if sys.byteorder != "little":
        raise Failure("the protocol's bytes are little-endian and so must this machine be")
    joined = join(zenoh, zenoh_client_config(zenoh, args.connect, args.zenoh_config), args, token)
    if joined is None:
        return 0
    session, session_key, config = joined
    try:
        try:
            cfg = parse_config(config, "the run's config.toml (from the welcome)")
        except Usage as e:
            raise Refused(str(e)) from None
        ports = ZenohPorts(zenoh, session, args, session_key, cfg)
        try:
            return fly(args, cfg, ports)
        finally:
            ports.close()
    finally:
        session.close()


def main(argv):
    try:
        if argv[:1] == ["--self-test"]:
            return self_test(argv[1:])
        if "--connect" in argv:
            args = RemoteArgs(argv)
        else:
            args = Args(argv)
            cfg = load_config(args.run_dir)
            if args.id >= cfg.agents:
                raise Usage(
                    f"agent id {args.id} is out of range: the run has {cfg.agents} agents (0..{cfg.agents})"
                )
    except Usage as e:
        print(f"flocking_agent.py: {e}", file=sys.stderr)
        return 2
    try:
        if isinstance(args, RemoteArgs):
            # Started by hand (or a service) on its own machine: no parent to die with.
            install_signals()
            return run_remote(args)
        die_with_parent()
        install_signals()
        return run(args, cfg)
    except Failure as e:
        print(f"flocking_agent.py {args.id}: {e}", file=sys.stderr)
        return e.code


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
