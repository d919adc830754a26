//! Reusable buffers for the large arrays of a Newton iteration (the stencils'
//! Hessians, the KKT values): a buffer is taken from its pool and goes back to it
//! when dropped, so the loop does not allocate, and above the allocator's mmap
//! threshold does not fault fresh pages in, at every evaluation.

use std::ops::{Deref, DerefMut};
use std::sync::{Arc, Mutex};

/// Buffers kept per pool (a Newton iteration holds a few evaluations at once).
const KEPT: usize = 8;

/// A pool of vectors of T.
#[derive(Debug)]
pub struct Pool<T> {
    free: Arc<Mutex<Vec<Vec<T>>>>,
}

impl<T> Default for Pool<T> {
    fn default() -> Self {
        Pool {
            free: Arc::new(Mutex::new(Vec::new())),
        }
    }
}

impl<T: Copy> Pool<T> {
    /// An empty pool (the same as `Default`).
    pub fn new() -> Self {
        Self::default()
    }

    /// A buffer of `len` elements, each `fill` if `zeroed`, else unspecified
    /// (previous contents or `fill`: for callers that overwrite every element).
    pub fn take(&self, len: usize, fill: T, zeroed: bool) -> Buffer<T> {
        let mut data = self
            .free
            .lock()
            .ok()
            .and_then(|mut f| f.pop())
            .unwrap_or_default();
        if zeroed {
            data.clear();
        }
        data.resize(len, fill);
        data.truncate(len);
        Buffer {
            data,
            pool: Some(self.free.clone()),
        }
    }
}

/// A vector that returns to its pool when dropped.
#[derive(Debug)]
pub struct Buffer<T> {
    data: Vec<T>,
    pool: Option<Arc<Mutex<Vec<Vec<T>>>>>,
}

impl<T> Buffer<T> {
    /// A buffer outside any pool.
    pub fn unpooled(data: Vec<T>) -> Self {
        Buffer { data, pool: None }
    }
}

impl<T: Clone> Clone for Buffer<T> {
    fn clone(&self) -> Self {
        Buffer {
            data: self.data.clone(),
            pool: self.pool.clone(),
        }
    }
}

impl<T> Deref for Buffer<T> {
    type Target = [T];
    fn deref(&self) -> &[T] {
        &self.data
    }
}

impl<T> DerefMut for Buffer<T> {
    fn deref_mut(&mut self) -> &mut [T] {
        &mut self.data
    }
}

impl<T> Drop for Buffer<T> {
    fn drop(&mut self) {
        if let Some(pool) = &self.pool {
            if let Ok(mut free) = pool.lock() {
                if free.len() < KEPT && self.data.capacity() > 0 {
                    free.push(std::mem::take(&mut self.data));
                }
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn buffers_return_to_their_pool_and_are_reused() {
        let pool = Pool::<f64>::new();
        let a = pool.take(1000, 0.0, true);
        let ptr = a.as_ptr();
        drop(a);
        let mut b = pool.take(500, 0.0, true);
        assert_eq!(b.as_ptr(), ptr);
        assert!(b.iter().all(|x| *x == 0.0) && b.len() == 500);
        b[3] = 7.0;
        drop(b);
        // not zeroed: the old contents may remain
        let c = pool.take(500, 0.0, false);
        assert_eq!((c.as_ptr(), c.len()), (ptr, 500));
        let z = pool.take(500, 0.0, true);
        assert!(z.iter().all(|x| *x == 0.0));
    }
}
