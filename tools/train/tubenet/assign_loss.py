"""Label assignment and the training loss.

Assignment: task-aligned top-k (TOOD / YOLOv8 style) over a widened candidate set. An anchor is
a candidate for a ground-truth box if its centre lies inside the box OR within 1.5 strides of
the box centre in both axes (a centre prior: tubes 2-7 px wide at imgsz 320 may contain no
stride-8 anchor centre at all, and in-box-only assignment would leave them without positives).
Among the candidates, the alignment metric t = score^0.5 * IoU^6 picks the top 10 anchors per
box (all levels compete); an anchor claimed by several boxes goes to the one it overlaps most.

Loss: the classification target is quality-aware: for each box, t normalised so its best
anchor gets that anchor's IoU (the rest proportionally less), trained with BCE; the box loss is
CIoU plus an L1 loss on the four edges in stride units (CIoU's gradient fades as IoU -> 1; L1
keeps pulling edges onto sub-pixel positions), both weighted by that same target so
well-aligned anchors dominate. Losses are normalised by the sum of the targets (gains: CIoU
7.5, BCE 0.5, L1 1.0).
"""
import math

import torch
import torch.nn.functional as F


def box_iou_xyxy(a, b, eps=1e-9):
    """Element-wise IoU of broadcastable [..., 4] boxes."""
    iw = (torch.min(a[..., 2], b[..., 2]) - torch.max(a[..., 0], b[..., 0])).clamp(min=0)
    ih = (torch.min(a[..., 3], b[..., 3]) - torch.max(a[..., 1], b[..., 1])).clamp(min=0)
    inter = iw * ih
    area_a = (a[..., 2] - a[..., 0]) * (a[..., 3] - a[..., 1])
    area_b = (b[..., 2] - b[..., 0]) * (b[..., 3] - b[..., 1])
    return inter / (area_a + area_b - inter + eps)


def ciou_xyxy(a, b, eps=1e-7):
    """Complete IoU (IoU - centre distance / enclosing diagonal - aspect term), element-wise."""
    w1, h1 = a[..., 2] - a[..., 0], (a[..., 3] - a[..., 1]).clamp(min=eps)
    w2, h2 = b[..., 2] - b[..., 0], (b[..., 3] - b[..., 1]).clamp(min=eps)
    iw = (torch.min(a[..., 2], b[..., 2]) - torch.max(a[..., 0], b[..., 0])).clamp(min=0)
    ih = (torch.min(a[..., 3], b[..., 3]) - torch.max(a[..., 1], b[..., 1])).clamp(min=0)
    inter = iw * ih
    iou = inter / (w1 * h1 + w2 * h2 - inter + eps)
    cw = torch.max(a[..., 2], b[..., 2]) - torch.min(a[..., 0], b[..., 0])
    ch = torch.max(a[..., 3], b[..., 3]) - torch.min(a[..., 1], b[..., 1])
    c2 = cw ** 2 + ch ** 2 + eps
    rho2 = ((a[..., 0] + a[..., 2] - b[..., 0] - b[..., 2]) ** 2 +
            (a[..., 1] + a[..., 3] - b[..., 1] - b[..., 3]) ** 2) / 4
    v = (4 / math.pi ** 2) * (torch.atan(w2 / h2) - torch.atan(w1 / h1)) ** 2
    with torch.no_grad():
        alpha = v / (v - iou + (1 + eps))
    return iou - (rho2 / c2 + v * alpha)


def cxcywh_to_xyxy(b):
    """[B, 4, N] cx cy w h -> [B, N, 4] x1 y1 x2 y2."""
    cx, cy, w, h = b.unbind(1)
    return torch.stack([cx - w / 2, cy - h / 2, cx + w / 2, cy + h / 2], -1)


@torch.no_grad()
def assign(scores, boxes, grid, stride, gt, gt_mask, topk=10, alpha=0.5, beta=6.0, radius=1.5,
           return_index=False):
    """Task-aligned top-k assignment (see the module docstring).

    scores [B, N, C] sigmoid, boxes [B, N, 4] xyxy (both detached), grid [N, 2] anchor centres,
    stride [N], gt [B, M, 5] (cls, xyxy), gt_mask [B, M].
    Returns target boxes [B, N, 4], target scores [B, N, C], foreground mask [B, N], and with
    return_index also the index [B, N] of each anchor's ground-truth row (the segmenter's mask
    loss needs it; meaningful where the mask is set)."""
    B, N, C = scores.shape
    M = gt.shape[1]
    gcls, gbox = gt[..., 0].long(), gt[..., 1:]
    ax, ay = grid[:, 0].view(1, 1, N), grid[:, 1].view(1, 1, N)
    x1, y1, x2, y2 = [gbox[..., k:k + 1] for k in range(4)]
    in_box = (ax > x1) & (ax < x2) & (ay > y1) & (ay < y2)
    r = radius * stride.view(1, 1, N)
    in_ctr = ((ax - (x1 + x2) / 2).abs() < r) & ((ay - (y1 + y2) / 2).abs() < r)
    cand = (in_box | in_ctr) & gt_mask[..., None]                               # [B, M, N]
    iou = box_iou_xyxy(gbox[:, :, None, :], boxes[:, None, :, :]).clamp(min=0) * cand
    sc = scores.permute(0, 2, 1).gather(1, gcls.clamp(0, C - 1)[..., None].expand(B, M, N))
    align = sc.pow(alpha) * iou.pow(beta) * cand
    k = min(topk, N)
    idx = align.topk(k, dim=-1).indices
    pos = torch.zeros_like(cand).scatter_(-1, idx, True) & cand
    multi = pos.sum(1, keepdim=True) > 1                                        # [B, 1, N]
    if multi.any():
        best = F.one_hot((iou * gt_mask[..., None]).argmax(1), M).permute(0, 2, 1).bool()
        pos = torch.where(multi, best & cand, pos)
    fg = pos.any(1)                                                             # [B, N]
    gi = pos.float().argmax(1)                                                  # [B, N]
    tbox = gbox.gather(1, gi[..., None].expand(B, N, 4))
    tcls = gcls.gather(1, gi)
    align = align * pos
    iou_pos = iou * pos
    norm = (align * iou_pos.amax(-1, keepdim=True) / (align.amax(-1, keepdim=True) + 1e-9)).amax(1)
    tscore = F.one_hot(tcls.clamp(0, C - 1), C).float() * (norm * fg)[..., None]
    if return_index:
        return tbox, tscore, fg, gi
    return tbox, tscore, fg


class DetLoss:
    """The training loss of a TubeNet (see the module docstring); gains as in YOLOv8."""

    def __init__(self, model, box_gain=7.5, cls_gain=0.5, l1_gain=1.0):
        self.grid = model.grid[0].t()          # [N, 2]
        self.stride = model.stride2[0, 0]      # [N]
        self.box_gain, self.cls_gain, self.l1_gain = box_gain, cls_gain, l1_gain

    def __call__(self, model, imgs, gt, gt_mask):
        """Returns (total loss, box loss, class loss) of a batch (the last two detached)."""
        xy, wh, logits = model.raw(imgs)
        wh = wh.clamp(max=8.0)  # keeps exp finite early on; never active for sane boxes
        pbox = cxcywh_to_xyxy(model.decode(xy, wh))                 # [B, N, 4]
        logits = logits.permute(0, 2, 1)                           # [B, N, C]
        tbox, tscore, fg = assign(logits.detach().sigmoid(), pbox.detach(), self.grid,
                                  self.stride, gt, gt_mask)
        tsum = tscore.sum().clamp(min=1.0)
        l_cls = F.binary_cross_entropy_with_logits(logits, tscore, reduction='sum') / tsum
        if fg.any():
            w = tscore.sum(-1)[fg]
            l_box = ((1.0 - ciou_xyxy(pbox[fg], tbox[fg])) * w).sum() / tsum
            # auxiliary L1 on the four edges in stride units: CIoU's gradient fades as IoU -> 1,
            # this keeps pulling the edges onto sub-pixel positions
            s = self.stride.expand(fg.shape)[fg][:, None]
            l_l1 = (((pbox[fg] - tbox[fg]).abs() / s).sum(-1) * w).sum() / tsum
        else:
            l_box = l_l1 = pbox.sum() * 0.0
        loss = self.box_gain * l_box + self.cls_gain * l_cls + self.l1_gain * l_l1
        return loss, l_box.detach(), l_cls.detach()
