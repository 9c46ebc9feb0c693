/**
 * The tiny async key-value interface autosave needs, so node tests use an in-memory fake and
 * the browser uses IndexedDB. Values are structured-cloneable data (strings and plain objects).
 */

export interface AsyncKeyValue {
  get(key: string): Promise<unknown>;
  set(key: string, value: unknown): Promise<void>;
  delete(key: string): Promise<void>;
  keys(): Promise<string[]>;
}

/** In-memory store; `structuredClone` on the way in and out, like IndexedDB. */
export function createMemoryKeyValue(initial?: Iterable<[string, unknown]>): AsyncKeyValue & {
  readonly map: Map<string, unknown>;
} {
  const map = new Map<string, unknown>(initial);
  return {
    map,
    get: (key) => Promise.resolve(map.has(key) ? structuredClone(map.get(key)) : undefined),
    set: (key, value) => {
      map.set(key, structuredClone(value));
      return Promise.resolve();
    },
    delete: (key) => {
      map.delete(key);
      return Promise.resolve();
    },
    keys: () => Promise.resolve([...map.keys()]),
  };
}

const STORE_NAME = 'kv';

function request<T>(req: IDBRequest<T>): Promise<T> {
  return new Promise<T>((resolve, reject) => {
    req.onsuccess = () => resolve(req.result);
    req.onerror = () => reject(req.error ?? new Error('IndexedDB request failed'));
  });
}

/**
 * IndexedDB-backed store (one database, one object store, out-of-line keys). Rejects when
 * IndexedDB is missing or blocked (private mode): callers treat that as "no autosave".
 */
export function createIndexedDbKeyValue(dbName = 'footpath'): AsyncKeyValue {
  let opened: Promise<IDBDatabase> | null = null;
  const open = (): Promise<IDBDatabase> => {
    if (opened !== null) return opened;
    opened = new Promise<IDBDatabase>((resolve, reject) => {
      if (typeof indexedDB === 'undefined') {
        reject(new Error('IndexedDB is not available'));
        return;
      }
      const req = indexedDB.open(dbName, 1);
      req.onupgradeneeded = () => {
        if (!req.result.objectStoreNames.contains(STORE_NAME)) {
          req.result.createObjectStore(STORE_NAME);
        }
      };
      req.onsuccess = () => resolve(req.result);
      req.onerror = () => reject(req.error ?? new Error('IndexedDB open failed'));
      req.onblocked = () => reject(new Error('IndexedDB is blocked by another tab'));
    });
    return opened;
  };
  const withStore = async <T>(
    mode: IDBTransactionMode,
    fn: (store: IDBObjectStore) => IDBRequest<T>,
  ): Promise<T> => {
    const db = await open();
    const tx = db.transaction(STORE_NAME, mode);
    const done = new Promise<void>((resolve, reject) => {
      tx.oncomplete = () => resolve();
      tx.onerror = () => reject(tx.error ?? new Error('IndexedDB transaction failed'));
      tx.onabort = () => reject(tx.error ?? new Error('IndexedDB transaction aborted'));
    });
    const result = await request(fn(tx.objectStore(STORE_NAME)));
    await done;
    return result;
  };
  return {
    get: (key) => withStore('readonly', (s) => s.get(key)) as Promise<unknown>,
    set: async (key, value) => {
      await withStore('readwrite', (s) => s.put(value, key));
    },
    delete: async (key) => {
      await withStore('readwrite', (s) => s.delete(key));
    },
    keys: async () => (await withStore('readonly', (s) => s.getAllKeys())).map(String),
  };
}
