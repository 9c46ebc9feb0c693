/**
 * The lil-gui panel: method, compare method and view (ghost / split), handles N, tension and the analysis parameters.
 * Each finished change is one store action (one undo step); the panel re-reads the document
 * after undo/redo so it always shows what the edit really uses.
 */
import GUI, { type Controller } from 'lil-gui';
import type { EditDocument, Method } from '../../core/doc/types';
import { METHODS } from '../../core/doc/types';
import type { AnalysisParams } from '../../core/gait/types';
import type { Preferences } from '../state/types';

export interface PanelActions {
  setMethod(method: Method): void;
  setCompare(method: Method | null): void;
  setCompareView(view: 'ghost' | 'split'): void;
  setParams(partial: Partial<AnalysisParams>): void;
  /** Sets N to the fewest handles whose spline the walk follows. */
  fitHandles(): void;
  /** In-place motion: opens it walked on a still floor, as a new clip. */
  walkInPlace(): void;
}

interface Model {
  method: Method;
  compare: string;
  compareView: 'ghost' | 'split';
  controls: number;
  tension: number;
  contactHeight: number;
  contactSpeed: number;
  lambdaAuto: boolean;
  lambda: number;
  turnLimitDeg: number;
  slopeWindow: number;
}

export class ParamPanel {
  private readonly gui: GUI;
  private readonly model: Model;
  private readonly controllers: Controller[] = [];
  private lambdaController: Controller;
  /** Only for in-place motion with sliding feet (core edit/travel.ts canWalk). */
  private walkController: Controller;
  /** True while the clip is in-place motion walkInPlace can make travel. */
  canWalk = false;
  private lastDoc: EditDocument | null = null;
  private lastCompare: Method | null | undefined;
  private lastCompareView: Preferences['compareView'] | undefined;
  private lastEnabled: boolean | undefined;
  private lastCanWalk: boolean | undefined;
  /** Measured λ of the clip, used as the starting value when λ is switched to fixed. */
  measuredLambda: number | null = null;

  constructor(container: HTMLElement, actions: PanelActions) {
    this.gui = new GUI({ container, title: 'Edit', width: 290 });
    this.gui.domElement.dataset.testid = 'gui';
    this.model = {
      method: 'footpath',
      compare: 'none',
      compareView: 'ghost',
      controls: 4,
      tension: 0,
      contactHeight: 0.06,
      contactSpeed: 0.6,
      lambdaAuto: true,
      lambda: 1,
      turnLimitDeg: 60,
      slopeWindow: 5,
    };
    const m = this.model;
    const add = (c: Controller) => {
      this.controllers.push(c);
      return c;
    };
    add(this.gui.add(m, 'method', [...METHODS]).name('method')).onChange((v: Method) =>
      actions.setMethod(v),
    );
    add(this.gui.add(m, 'compare', ['none', ...METHODS]).name('compare')).onChange((v: string) =>
      actions.setCompare(v === 'none' ? null : (v as Method)),
    );
    add(this.gui.add(m, 'compareView', ['ghost', 'split']).name('compare view')).onChange(
      (v: 'ghost' | 'split') => actions.setCompareView(v),
    );
    add(this.gui.add(m, 'controls', 4, 16, 1).name('handles N')).onFinishChange((v: number) =>
      actions.setParams({ controls: Math.round(v) }),
    );
    add(this.gui.add({ fit: () => actions.fitHandles() }, 'fit').name('fit handles to the walk'));
    this.walkController = add(
      this.gui.add({ walk: () => actions.walkInPlace() }, 'walk').name('walk it on a still floor'),
    );
    add(this.gui.add(m, 'tension', -0.5, 0.9, 0.05).name('tension')).onFinishChange((v: number) =>
      actions.setParams({ tension: v }),
    );
    const analysis = this.gui.addFolder('Analysis');
    add(
      analysis.add(m, 'contactHeight', 0.01, 0.25, 0.005).name('contact height ×leg'),
    ).onFinishChange((v: number) => actions.setParams({ contactHeight: v }));
    add(analysis.add(m, 'contactSpeed', 0.05, 3, 0.05).name('contact speed leg/s')).onFinishChange(
      (v: number) => actions.setParams({ contactSpeed: v }),
    );
    add(analysis.add(m, 'lambdaAuto').name('λ auto')).onChange((auto: boolean) =>
      actions.setParams({ lambda: auto ? null : m.lambda }),
    );
    this.lambdaController = add(
      analysis.add(m, 'lambda', 0.01, 1000).name('λ fixed (units)'),
    ).onFinishChange((v: number) => {
      if (!m.lambdaAuto && v > 0) actions.setParams({ lambda: v });
    });
    add(analysis.add(m, 'turnLimitDeg', 10, 120, 1).name('turn limit °')).onFinishChange(
      (v: number) => actions.setParams({ turnLimitDeg: v }),
    );
    add(analysis.add(m, 'slopeWindow', 5, 10, 1).name('slope window m')).onFinishChange(
      (v: number) => actions.setParams({ slopeWindow: Math.round(v) }),
    );
  }

  /** Mirrors the document and preferences into the controls (after undo, load, links). */
  sync(doc: EditDocument, prefs: Preferences, enabled: boolean): void {
    // Handle moves (every drag frame) change the document but nothing the panel shows.
    const last = this.lastDoc;
    const same =
      last !== null &&
      last.method === doc.method &&
      (last.params === doc.params ||
        (Object.keys(doc.params) as (keyof AnalysisParams)[]).every(
          (k) => last.params[k] === doc.params[k],
        ));
    if (
      same &&
      prefs.compare === this.lastCompare &&
      prefs.compareView === this.lastCompareView &&
      enabled === this.lastEnabled &&
      this.canWalk === this.lastCanWalk
    )
      return;
    this.lastCanWalk = this.canWalk;
    this.lastDoc = doc;
    this.lastEnabled = enabled;
    this.lastCompare = prefs.compare;
    this.lastCompareView = prefs.compareView;
    const m = this.model;
    const p = doc.params;
    m.method = doc.method;
    m.compare = prefs.compare ?? 'none';
    m.compareView = prefs.compareView;
    m.controls = p.controls;
    m.tension = p.tension;
    m.contactHeight = p.contactHeight;
    m.contactSpeed = p.contactSpeed;
    m.lambdaAuto = p.lambda === null;
    if (p.lambda !== null) m.lambda = p.lambda;
    else if (this.measuredLambda !== null) m.lambda = Number(this.measuredLambda.toFixed(2));
    m.turnLimitDeg = p.turnLimitDeg;
    m.slopeWindow = p.slopeWindow;
    for (const c of this.controllers) {
      c.updateDisplay();
      c.enable(enabled);
    }
    this.lambdaController.enable(enabled && !m.lambdaAuto);
    this.walkController.show(this.canWalk);
  }
}
