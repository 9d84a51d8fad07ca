"""The TubeNet network: presets 'n' (the shipped model), 'p' and 's'.

Conv-BN-ReLU everywhere (ReLU, not SiLU: cv2.dnn fuses Conv+BN+ReLU into one layer, while SiLU
exports as Sigmoid+Mul, two extra memory passes per layer, which costs single-thread latency).
Backbone: a 4x4 stride-4 patch conv (layers at 160x160 were the slowest in cv2.dnn), then
stride-2 3x3 convs to strides 8, 16, 32, each followed by a small CSP block (two 1x1 branches,
one of them through a residual pair of 3x3 convs, concatenated and fused by a 1x1). Neck:
top-down FPN (nearest upsample x2 + concat + CSP block) from stride 32 to 16 to 8. Heads at
strides 8, 16, 32: a shared 3x3 conv then 1x1 convs giving xy (2), wh (2) and class logits (nc)
(presets 'p' and 's' use one 3x3 conv per branch). xy and wh are separate 1x1 convs so the
decode needs no Split/Slice:

    cx = (gx + 0.5 + dx) * s,   cy = (gy + 0.5 + dy) * s,   w = exp(dw) * s,   h = exp(dh) * s

with (gx + 0.5) * s and s precomputed as constants of full shape [1, 2, N] (no broadcasting, no
Shape/Gather in the graph).
"""
import math

import torch
import torch.nn as nn
import torch.nn.functional as F

STRIDES = (8, 16, 32)


class ConvBNAct(nn.Module):
    """Conv (no bias, 'same' padding for odd k; even k: patchify) + BatchNorm + ReLU."""

    def __init__(self, c1, c2, k=3, s=1):
        super().__init__()
        self.conv = nn.Conv2d(c1, c2, k, s, k // 2 if k % 2 else 0, bias=False)
        self.bn = nn.BatchNorm2d(c2, eps=1e-3, momentum=0.03)
        self.act = nn.ReLU(inplace=True)

    def forward(self, x):
        return self.act(self.bn(self.conv(x)))


class CSPBlock(nn.Module):
    """1x1 split into two halves (two convs, no Split op); one half through n residual 3x3 pairs;
    concat; 1x1 fuse."""

    def __init__(self, c1, c2, n=1):
        super().__init__()
        h = max(c2 // 2, 8)
        self.a = ConvBNAct(c1, h, 1)
        self.b = ConvBNAct(c1, h, 1)
        self.m = nn.ModuleList(nn.Sequential(ConvBNAct(h, h, 3), ConvBNAct(h, h, 3))
                               for _ in range(n))
        self.out = ConvBNAct(2 * h, c2, 1)

    def forward(self, x):
        b = self.b(x)
        for m in self.m:
            b = b + m(b)
        return self.out(torch.cat([self.a(x), b], 1))


class Up2(nn.Module):
    """Nearest x2 upsample."""

    def forward(self, x):
        return F.interpolate(x, scale_factor=2.0, mode='nearest')


class Head(nn.Module):
    """Decoupled (a 3x3 conv per branch) or shared (one 3x3 conv feeding all 1x1 outputs)."""

    def __init__(self, c, ch, nc, shared=False):
        super().__init__()
        self.reg = ConvBNAct(c, ch, 3)
        self.cls = None if shared else ConvBNAct(c, ch, 3)
        self.xy = nn.Conv2d(ch, 2, 1)
        self.wh = nn.Conv2d(ch, 2, 1)
        self.logit = nn.Conv2d(ch, nc, 1)

    def forward(self, x):
        r = self.reg(x)
        return self.xy(r), self.wh(r), self.logit(r if self.cls is None else self.cls(x))


MODEL_CFGS = {
    # name: backbone widths (strides 2, 4, 8, 16, 32; the first is unused with the 'patch4'
    # stem), neck widths (s16, s8), width of the stride-4 detail branch fed into the stride-8
    # neck (0: none), head width, CSP depth after the stride-4..32 convs, stem ('conv': 3x3 s2
    # + 3x3 s2; 'patch4': one 4x4 stride-4 conv, which is much cheaper in cv2.dnn than convs at
    # 160x160), shared head
    'n': dict(bb=(16, 32, 48, 80, 112), neck=(56, 40), detail=0, head=32, depth=(0, 1, 1, 1),
              stem='patch4', shared=True),
    'p': dict(bb=(16, 24, 32, 64, 96), neck=(48, 32), detail=0, head=24, depth=(0, 1, 1, 1),
              stem='patch4', shared=False),
    's': dict(bb=(16, 32, 64, 96, 128), neck=(96, 64), detail=16, head=48, depth=(1, 1, 1, 1),
              stem='conv', shared=False),
}


def stage(c1, c2, n, first=None):
    """A downsampling conv (`first`, or a 3x3 stride-2 ConvBNAct) then a CSP block of depth n."""
    layers = [first or ConvBNAct(c1, c2, 3, 2)]
    if n:
        layers.append(CSPBlock(c2, c2, n))
    return nn.Sequential(*layers)


class TubeNet(nn.Module):
    """The detector; forward() is the exported graph: [B, 3, S, S] -> [B, 4 + nc, N]."""

    def __init__(self, nc=1, imgsz=320, cfg='n'):
        super().__init__()
        c = MODEL_CFGS[cfg]
        b, (n16, n8), hc, d = c['bb'], c['neck'], c['head'], c['depth']
        self.nc, self.imgsz, self.cfg = nc, imgsz, cfg
        if c['stem'] == 'patch4':
            self.stem = nn.Identity()
            self.s4 = stage(3, b[1], d[0], ConvBNAct(3, b[1], 4, 4))
        else:
            self.stem = ConvBNAct(3, b[0], 3, 2)
            self.s4 = stage(b[0], b[1], d[0])
        self.s8 = stage(b[1], b[2], d[1])
        self.s16 = stage(b[2], b[3], d[2])
        self.s32 = stage(b[3], b[4], d[3])
        self.up = Up2()
        self.n16 = CSPBlock(b[4] + b[3], n16, 1)
        dc = c.get('detail', 0)
        # stride-4 detail for the stride-8 head: edges at twice the resolution help tight boxes
        self.detail = ConvBNAct(b[1], dc, 3, 2) if dc else None
        self.n8 = CSPBlock(n16 + b[2] + dc, n8, 1)
        sh = c['shared']
        self.heads = nn.ModuleList([Head(n8, hc, nc, sh), Head(n16, hc, nc, sh),
                                    Head(b[4], hc, nc, sh)])
        self.sizes = [(imgsz // s) * (imgsz // s) for s in STRIDES]
        grid, strd = make_grid(imgsz)
        self.register_buffer('grid', grid, persistent=False)     # [1, 2, N] anchor centres, px
        self.register_buffer('stride2', strd, persistent=False)  # [1, 2, N] anchor strides
        self._init_bias()

    def _init_bias(self):
        for h, s in zip(self.heads, STRIDES):
            # prior ~1 object per (imgsz/s)^2 * 1/5 cells, as in YOLOv5/v8
            nn.init.constant_(h.logit.bias, math.log(5 / self.nc / (self.imgsz / s) ** 2))
            nn.init.zeros_(h.xy.bias)
            nn.init.normal_(h.xy.weight, std=0.01)
            nn.init.constant_(h.wh.bias, math.log(2.0))  # initial boxes 2 strides wide
            nn.init.normal_(h.wh.weight, std=0.01)

    def features(self, x):
        """Backbone + neck: (stride-4 stem feature, neck features at strides 8, 16, 32)."""
        x = self.stem(x)
        p4 = self.s4(x)
        p8 = self.s8(p4)
        p16 = self.s16(p8)
        p32 = self.s32(p16)
        f16 = self.n16(torch.cat([self.up(p32), p16], 1))
        f8 = [self.up(f16), p8] + ([self.detail(p4)] if self.detail is not None else [])
        f8 = self.n8(torch.cat(f8, 1))
        return p4, f8, f16, p32

    def raw(self, x):
        """Returns xy offsets [B, 2, N], log-sizes [B, 2, N], class logits [B, nc, N]."""
        _, f8, f16, p32 = self.features(x)
        xys, whs, cls = [], [], []
        for head, f, n in zip(self.heads, (f8, f16, p32), self.sizes):
            a, b, c = head(f)
            # -1 batch and constant sizes: a Reshape with a constant shape, no Shape/Gather
            xys.append(a.reshape(-1, 2, n))
            whs.append(b.reshape(-1, 2, n))
            cls.append(c.reshape(-1, self.nc, n))
        return torch.cat(xys, 2), torch.cat(whs, 2), torch.cat(cls, 2)

    def decode(self, xy, wh):
        """cx, cy = grid + offset * stride; w, h = exp(log-size) * stride; in input pixels."""
        return torch.cat([xy * self.stride2 + self.grid, torch.exp(wh) * self.stride2], 1)

    def forward(self, x):
        """Inference / export: [B, 4 + nc, N] (cx, cy, w, h, sigmoid scores)."""
        xy, wh, cls = self.raw(x)
        return torch.cat([self.decode(xy, wh), torch.sigmoid(cls)], 1)


def make_grid(imgsz):
    """Anchor centres and strides over STRIDES, each [1, 2, N] float32, in input pixels."""
    gs, ss = [], []
    for s in STRIDES:
        n = imgsz // s
        gy, gx = torch.meshgrid(torch.arange(n, dtype=torch.float32),
                                torch.arange(n, dtype=torch.float32), indexing='ij')
        gs.append(torch.stack([gx.reshape(-1), gy.reshape(-1)], 0) * s + s / 2)
        ss.append(torch.full((2, n * n), float(s)))
    return torch.cat(gs, 1)[None], torch.cat(ss, 1)[None]


def count_macs(model, imgsz):
    """Multiply-accumulates of Conv2d layers for one imgsz x imgsz image (forward hooks)."""
    macs = []

    def hook(m, i, o):
        macs.append(o.numel() * (m.in_channels // m.groups) * m.kernel_size[0] * m.kernel_size[1])
    hs = [m.register_forward_hook(hook) for m in model.modules() if isinstance(m, nn.Conv2d)]
    was = model.training
    model.eval()
    with torch.no_grad():
        model(torch.zeros(1, 3, imgsz, imgsz))
    model.train(was)
    for h in hs:
        h.remove()
    return sum(macs)
