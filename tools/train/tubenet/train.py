"""Training: seeding, data set-up, optimiser and schedule, EMA, the epoch loop, the log.

AdamW, linear warm-up then cosine decay, weight EMA (the EMA weights are evaluated and
exported), light deterministic augmentation (random scale +-10 %, translate +-5 %, h-flip, HSV
jitter; the last --fine-epochs epochs drop scale/translate and train on the exact inference
letterbox). The weights are bit-identical for the same seed and --threads (different thread
counts may change the floating-point summation order in the convolutions).
"""
import copy
import csv
import math
import random
import sys
import time
from pathlib import Path

import cv2
import numpy as np
import torch

from .assign_loss import DetLoss
from .coco_eval import evaluate_torch
from .data import list_images, load_data_yaml
from .dataset import DetDataset, EpochBatchSampler, collate, worker_init
from .export import bench_cv2, check_onnx_cv2, export_onnx, sha256
from .model import count_macs

AUG = dict(scale=0.1, translate=0.05, fliplr=0.5, hsv_h=0.015, hsv_s=0.7, hsv_v=0.4)
LOG_FIELDS = ['epoch', 'loss', 'box_loss', 'cls_loss', 'lr', 'epoch_s', 'elapsed_s', 'val_AP50',
              'val_AP50_95', 'val_found_iou0.8']


def fmt_time(s):
    """Seconds -> 'h:mm:ss'."""
    s = int(round(s))
    return f'{s // 3600}:{s % 3600 // 60:02d}:{s % 60:02d}'


def seed_everything(seed, threads):
    """Thread counts, every global generator, deterministic torch algorithms."""
    torch.set_num_threads(threads)
    cv2.setNumThreads(threads)
    torch.manual_seed(seed)
    np.random.seed(seed)
    random.seed(seed)
    torch.use_deterministic_algorithms(True, warn_only=True)


def load_file_lists(args):
    """Reads --data; returns (train files, val files, nc, names, dataset root) after the
    --subset / --val-subset cuts."""
    splits, nc, names = load_data_yaml(args.data)
    data_root = Path(args.data).resolve().parent
    train_files = list_images(splits['train'])
    val_files = list_images(splits['val'])
    if args.subset:
        train_files = train_files[:args.subset]
    if args.val_subset:
        val_files = val_files[:args.val_subset]
    print(f'data: {args.data}  nc={nc} names={names}  train={len(train_files)} '
          f'val={len(val_files)}', flush=True)
    return train_files, val_files, nc, names, data_root


def make_train_data(args, train_files):
    """The cached training set, its batch sampler and the DataLoader keyword arguments."""
    t0 = time.time()
    ds = DetDataset(train_files, args.imgsz, not args.no_aug, args.seed, AUG)
    print(f'cached {len(ds)} train images in {time.time() - t0:.1f} s', flush=True)
    sampler = EpochBatchSampler(len(ds), args.batch, args.seed, shuffle=True,
                                drop_last=len(ds) >= args.batch)
    loader_kw = dict(batch_sampler=sampler, collate_fn=collate, num_workers=args.workers)
    if args.workers:
        loader_kw.update(worker_init_fn=worker_init, persistent_workers=False)
    return ds, sampler, loader_kw


def model_size(model, args):
    """Prints and returns (parameters, multiply-accumulates at --imgsz)."""
    nparams = sum(p.numel() for p in model.parameters())
    macs = count_macs(model, args.imgsz)
    print(f'model TubeNet-{args.model}: {nparams:,} params, {macs / 1e6:.0f} M MACs '
          f'({2 * macs / 1e9:.2f} GFLOPs) at {args.imgsz}', flush=True)
    return nparams, macs


class ModelEMA:
    """Exponential moving average of the weights (and BN buffers), decay ramped up."""

    def __init__(self, model, decay=0.999, tau=500):
        self.ema = copy.deepcopy(model).eval()
        for p in self.ema.parameters():
            p.requires_grad_(False)
        self.decay, self.tau, self.updates = decay, tau, 0

    @torch.no_grad()
    def update(self, model):
        """One EMA step towards the model's current weights."""
        self.updates += 1
        d = self.decay * (1 - math.exp(-self.updates / self.tau))
        msd = model.state_dict()
        for k, v in self.ema.state_dict().items():
            if v.dtype.is_floating_point:
                v.mul_(d).add_(msd[k].detach(), alpha=1 - d)
            else:
                v.copy_(msd[k])


def make_optimizer(model, lr, weight_decay):
    """AdamW; weight decay on the conv kernels only (not on BN weights and biases)."""
    decay, no_decay = [], []
    for _, p in model.named_parameters():
        (decay if p.ndim == 4 else no_decay).append(p)
    return torch.optim.AdamW([{'params': decay, 'weight_decay': weight_decay},
                              {'params': no_decay, 'weight_decay': 0.0}],
                             lr=lr, betas=(0.937, 0.999))


def warmup_cosine(peak, epochs, warmup_epochs, iters, lrf=0.01):
    """Learning rate per iteration: linear warm-up from 0.1 peak, then cosine down to lrf peak."""
    total = epochs * iters
    warm = max(int(warmup_epochs * iters), 1)

    def lr_at(it):
        if it < warm:
            return peak * (0.1 + 0.9 * it / warm)
        q = (it - warm) / max(total - warm, 1)
        return peak * (lrf + (1 - lrf) * 0.5 * (1 + math.cos(math.pi * q)))
    return lr_at


class Trainer:
    """The optimisation state of a run: model, EMA, loss, optimiser, schedule, iteration."""

    def __init__(self, model, args, iters_per_epoch):
        self.model = model
        self.ema = ModelEMA(model)
        self.crit = DetLoss(model)
        self.opt = make_optimizer(model, args.lr, args.weight_decay)
        self.lr_at = warmup_cosine(args.lr, args.epochs, args.warmup_epochs, iters_per_epoch)
        self.it = 0

    def train_epoch(self, loader, epoch):
        """One pass over the loader; returns the summed (loss, box, cls) and the batch count."""
        model, opt = self.model, self.opt
        model.train()
        sums = np.zeros(3)
        nb = 0
        for imgs, gt, gmask, _ in loader:
            for g in opt.param_groups:
                g['lr'] = self.lr_at(self.it)
            loss, lb, lc = self.crit(model, imgs, gt, gmask)
            opt.zero_grad(set_to_none=True)
            loss.backward()
            torch.nn.utils.clip_grad_norm_(model.parameters(), 10.0)
            opt.step()
            self.ema.update(model)
            self.it += 1
            nb += 1
            sums += [float(loss), float(lb), float(lc)]
            if not np.isfinite(float(loss)):
                sys.exit(f'non-finite loss at epoch {epoch + 1}, iteration {self.it}')
        return sums, nb


class TrainLog:
    """train_log.csv: one row per epoch (val columns when evaluated) and a final val row."""

    def __init__(self, path, fields=None):
        self.path = path
        self.fields = fields or LOG_FIELDS
        with open(path, 'w', newline='') as f:
            csv.DictWriter(f, self.fields).writeheader()

    def write(self, row):
        """Appends a row; floats with 6 significant digits, missing columns empty."""
        with open(self.path, 'a', newline='') as f:
            csv.DictWriter(f, self.fields).writerow({k: (f'{v:.6g}' if isinstance(v, float) else v)
                                                     for k, v in row.items()})


def val_columns(m):
    """The log's val columns from coco_metrics() results."""
    return {'val_AP50': m['AP50'], 'val_AP50_95': m['AP50_95'],
            'val_found_iou0.8': m['found_iou0.8_conf0.25']}


def fit(trainer, ds, sampler, loader_kw, args, val_gts, log):
    """All epochs: per epoch the data stream is re-seeded, the log row printed and written,
    val evaluated every --eval-every epochs (not at the last). Returns the training seconds."""
    t_train = time.time()
    for epoch in range(args.epochs):
        ds.epoch = sampler.epoch = epoch
        ds.geometric = epoch < args.epochs - args.fine_epochs
        loader = torch.utils.data.DataLoader(ds, **loader_kw)
        te = time.time()
        sums, nb = trainer.train_epoch(loader, epoch)
        dt = time.time() - te
        elapsed = time.time() - t_train
        eta = elapsed / (epoch + 1) * (args.epochs - epoch - 1)
        row = dict(epoch=epoch + 1, loss=sums[0] / nb, box_loss=sums[1] / nb,
                   cls_loss=sums[2] / nb, lr=trainer.lr_at(trainer.it - 1), epoch_s=dt,
                   elapsed_s=elapsed)
        msg = (f'epoch {epoch + 1:3d}/{args.epochs}  loss {row["loss"]:.4f} '
               f'(box {row["box_loss"]:.4f} cls {row["cls_loss"]:.4f})  lr {row["lr"]:.2e}  '
               f'{dt:.1f} s  ETA {fmt_time(eta)}')
        last = epoch + 1 == args.epochs
        if args.eval_every and (epoch + 1) % args.eval_every == 0 and not last:
            m = evaluate_torch(trainer.ema.ema, val_gts, args.imgsz)
            row.update(val_columns(m))
            msg += (f'  val AP50 {m["AP50"]:.4f} AP50-95 {m["AP50_95"]:.4f} '
                    f'found@0.8 {m["found_iou0.8_conf0.25"]:.4f}')
        print(msg, flush=True)
        log.write(row)
    return time.time() - t_train


def final_eval(model, val_gts, args, log):
    """Evaluates the final (EMA) model on val, logs and prints it; returns the metrics."""
    m = evaluate_torch(model, val_gts, args.imgsz)
    log.write(dict(epoch=args.epochs, **val_columns(m)))
    print(f'val: P {m["precision"]:.4f} R {m["recall"]:.4f} AP50 {m["AP50"]:.4f} '
          f'AP50-95 {m["AP50_95"]:.4f}  found@IoU0.8 {m["found_iou0.8_conf0.25"]:.4f}',
          flush=True)
    return m


def export_run(model, args, out, nc, names, check_image):
    """Saves weights.pt, exports and checks the ONNX (cv2.dnn vs PyTorch on check_image,
    optional timing), writes its .sha256. Returns (ONNX path, its metrics.json entry)."""
    torch.save({'model': model.state_dict(), 'cfg': args.model, 'nc': nc, 'names': names,
                'imgsz': args.imgsz}, out / 'weights.pt')
    onnx_path = out / f'tubenet_{args.model}_{args.imgsz}.onnx'
    ops = export_onnx(model, args.imgsz, onnx_path)
    chk = check_onnx_cv2(model, onnx_path, check_image, args.imgsz)
    print(f'onnx: {onnx_path} ops={ops} cv2.dnn output {chk["shape"]} max|diff| '
          f'{chk["max_abs_diff"]:.2e} (boxes {chk["max_abs_diff_boxes"]:.2e}, '
          f'scores {chk["max_abs_diff_scores"]:.2e})', flush=True)
    if chk['max_abs_diff_scores'] > 1e-4 or chk['max_rel_diff_boxes'] > 1e-4:
        print('WARNING: cv2.dnn output differs from PyTorch by more than 1e-4', flush=True)
    bench = bench_cv2(onnx_path, check_image, args.imgsz, 1, runs=args.bench_runs) \
        if args.bench_runs else None
    if bench:
        print(f'cv2.dnn 1 thread, letterbox+blob+forward of a {bench["frame"]} frame: median '
              f'{bench["median_ms"]:.2f} ms (p90 {bench["p90_ms"]:.2f})', flush=True)
    digest = sha256(onnx_path)
    (out / f'{onnx_path.name}.sha256').write_text(f'{digest}  {onnx_path.name}\n')
    return onnx_path, dict(path=str(onnx_path), bytes=onnx_path.stat().st_size, sha256=digest,
                           opset=12, ops=ops, cv2_check=chk, cv2_bench=bench)


def versions():
    """The versions that make a run reproducible."""
    return dict(python=sys.version.split()[0], torch=torch.__version__, numpy=np.__version__,
                opencv=cv2.__version__)
