"""TubeSegNet: the TubeNet detector plus YOLOv8-seg style instance masks.

The backbone, neck and box/class heads are TubeNet's (model.py), with nc class channels. Added:

* a prototype branch at stride 4: the stride-8 neck feature upsampled x2 (nearest), concatenated
  with the stride-4 stem feature (fine edges), two 3x3 Conv-BN-ReLU, a 1x1 conv to M maps;
* per stride head, a 1x1 conv from the head's box feature to M raw mask coefficients.

An instance's mask is sigmoid(sum_m coef_m * proto_m) on the S/4 x S/4 grid, cut to its box.
forward() is the exported graph:

    output0 [B, 4 + nc + M, N]   cx, cy, w, h (input px), nc sigmoid scores, M coefficients
    output1 [B, M, S/4, S/4]     raw prototypes

Everything stays in the OpenCV-4.6-safe op set (Conv, Relu, Concat, Resize, Reshape, Add, Mul,
Exp, Sigmoid): the coefficients are a separate conv, so output0 is one Concat, no Split/Slice.
"""
import torch
import torch.nn as nn

from .model import MODEL_CFGS, ConvBNAct, TubeNet

PROTO_CH = 16  # width of the stride-4 convs: they run on (S/4)^2 cells, the costliest layers


class Proto(nn.Module):
    """Stride-8 neck feature (x2 up) + stride-4 stem feature -> M prototype maps at stride 4."""

    def __init__(self, c8, c4, ch, m):
        super().__init__()
        self.fuse = ConvBNAct(c8 + c4, ch, 3)
        self.refine = ConvBNAct(ch, ch, 3)
        self.out = nn.Conv2d(ch, m, 1)

    def forward(self, up8, p4):
        return self.out(self.refine(self.fuse(torch.cat([up8, p4], 1))))


class TubeSegNet(TubeNet):
    """TubeNet + prototypes + mask coefficients (see the module docstring)."""

    def __init__(self, nc, imgsz=640, cfg='n', masks=16, proto_ch=PROTO_CH):
        super().__init__(nc, imgsz, cfg)
        c = MODEL_CFGS[cfg]
        self.nm = masks
        c4, c8, c16, c32 = c['bb'][1], c['neck'][1], c['neck'][0], c['bb'][4]
        self.proto = Proto(c8, c4, proto_ch, masks)
        self.coefs = nn.ModuleList(nn.Conv2d(c['head'], masks, 1) for _ in (c8, c16, c32))
        for m in self.coefs:
            nn.init.normal_(m.weight, std=0.01)
            nn.init.zeros_(m.bias)

    def raw_seg(self, x):
        """Returns xy [B, 2, N], log-sizes [B, 2, N], class logits [B, nc, N], mask coefficients
        [B, M, N], prototypes [B, M, S/4, S/4] (of a crop: its own size / 4)."""
        p4, f8, f16, p32 = self.features(x)
        xys, whs, cls, cfs = [], [], [], []
        for head, coef, f in zip(self.heads, self.coefs, (f8, f16, p32)):
            n = f.shape[2] * f.shape[3]  # a Python int: a constant in the exported Reshape
            r = head.reg(f)
            xys.append(head.xy(r).reshape(-1, 2, n))
            whs.append(head.wh(r).reshape(-1, 2, n))
            cls.append(head.logit(r if head.cls is None else head.cls(f)).reshape(-1, self.nc, n))
            cfs.append(coef(r).reshape(-1, self.nm, n))
        protos = self.proto(self.up(f8), p4)
        return (torch.cat(xys, 2), torch.cat(whs, 2), torch.cat(cls, 2), torch.cat(cfs, 2),
                protos)

    def decode_at(self, xy, wh, grid, stride2):
        """As TubeNet.decode, with an explicit anchor grid (training crops are smaller than S)."""
        return torch.cat([xy * stride2 + grid, torch.exp(wh) * stride2], 1)

    def forward(self, x):
        """Inference / export: (output0 [B, 4 + nc + M, N], output1 [B, M, S/4, S/4])."""
        xy, wh, cls, cf, protos = self.raw_seg(x)
        return torch.cat([self.decode(xy, wh), torch.sigmoid(cls), cf], 1), protos
